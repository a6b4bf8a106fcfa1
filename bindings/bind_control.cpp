// Bindings of cpp/control/ (filled in by the issue that builds cpp/control/).
#include "common.h"

void bind_control(py::module_& m) { m.attr("available") = false; }

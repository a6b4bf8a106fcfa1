// Bindings of cpp/vision/ (filled in by the issue that builds cpp/vision/).
#include "common.h"

void bind_vision(py::module_& m) { m.attr("available") = false; }

// Bindings of cpp/sim/ (filled in by the issue that builds cpp/sim/).
#include "common.h"

void bind_sim(py::module_& m) { m.attr("available") = false; }

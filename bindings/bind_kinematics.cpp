// Bindings of cpp/kinematics/ (filled in by the issue that builds cpp/kinematics/).
#include "common.h"

void bind_kinematics(py::module_& m) { m.attr("available") = false; }

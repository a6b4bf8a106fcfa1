#include "common.h"

void bind_game(py::module_& m) { m.attr("available") = false; }

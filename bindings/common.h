// Shared helpers for the binding files. Logic lives in cpp/; these only convert types.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace baxter::sim {
struct Touch;
}
// A touchscreen touch as the dict Python sees (defined in bind_sim.cpp; bind_control.cpp uses it too).
py::dict touch_dict(const baxter::sim::Touch& t);

// One function per folder of cpp/, each filling its own submodule of baxter2048._core.
void bind_game(py::module_& m);
void bind_kinematics(py::module_& m);
void bind_sim(py::module_& m);
void bind_control(py::module_& m);
void bind_vision(py::module_& m);

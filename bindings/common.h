// Shared helpers for the binding files. Logic lives in cpp/; these only convert types.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "game/direction.h"

namespace py = pybind11;

// A game::Direction from a bound Direction, an integer 0..3 (not a bool) or a word (bind_game.cpp):
// every binding that takes a direction takes it through this.
baxter::game::Direction direction_from(const py::handle& direction);

// One function per folder of cpp/, each filling its own submodule of baxter2048._core.
void bind_game(py::module_& m);
void bind_kinematics(py::module_& m);
void bind_sim(py::module_& m);
void bind_control(py::module_& m);
void bind_vision(py::module_& m);

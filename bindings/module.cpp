// baxter2048._core: the one extension module. Each folder of cpp/ is a submodule.
// C++ exceptions become Python ones: std::invalid_argument -> ValueError, std::out_of_range ->
// IndexError, std::runtime_error -> RuntimeError (pybind11's standard translation).
#include "common.h"

PYBIND11_MODULE(_core, m) {
  m.doc() = "baxter2048 C++ core";
  auto game = m.def_submodule("game", "2048 bitboard engine, heuristics, expectimax");
  bind_game(game);
  auto kin = m.def_submodule("kinematics", "Baxter right-arm kinematics (urdfdom + KDL)");
  bind_kinematics(kin);
  auto sim = m.def_submodule("sim", "MuJoCo world, rendering, touchscreen");
  bind_sim(sim);
  auto control = m.def_submodule("control", "iLQR and the swipe task");
  bind_control(control);
  auto vision = m.def_submodule("vision", "OpenCV board extraction");
  bind_vision(vision);
}

// Bindings of cpp/game/: boards cross as 4x4 int64 arrays of tile values or as uint64 bitboards.
#include <stdexcept>
#include <string>

#include "common.h"
#include "game/batch.h"
#include "game/direction.h"
#include "game/expectimax.h"
#include "game/game.h"
#include "game/heuristics.h"
#include "game/move_tables.h"
#include "game/play.h"
#include "game/transition_batch.h"
#include "game/values.h"

using namespace baxter::game;

namespace {

Values values_from(const py::array& a) {
  auto arr = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!arr) throw std::invalid_argument("board must be an array of integers");
  const bool ok = (arr.ndim() == 2 && arr.shape(0) == 4 && arr.shape(1) == 4) || (arr.ndim() == 1 && arr.shape(0) == 16);
  if (!ok) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < arr.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(arr.shape(i));
    throw std::invalid_argument("board must have shape (4, 4) or (16,), got " + shape + ")");
  }
  Values v{};
  const int64_t* p = arr.data();
  for (int i = 0; i < 16; ++i) v[i] = p[i];
  return v;
}

py::array_t<int64_t> array_from(const Values& v) {
  py::array_t<int64_t> out({4, 4});
  int64_t* p = out.mutable_data();
  for (int i = 0; i < 16; ++i) p[i] = v[i];
  return out;
}

py::dict record_dict(const GameRecord& r) {
  py::dict d;
  d["seed"] = r.seed;
  d["score"] = r.score;
  d["moves"] = r.moves;
  d["max_tile"] = r.max_exponent ? (int64_t{1} << r.max_exponent) : 0;
  py::dict reach;
  for (int e = 1; e < 16; ++e)
    if (r.first_reach[e] >= 0) reach[py::int_(int64_t{1} << e)] = r.first_reach[e];
  d["first_reach"] = reach;
  d["decision_s"] = r.decision_s;
  return d;
}

using BitsIn = py::array_t<uint64_t, py::array::c_style | py::array::forcecast>;

// A GameBatch step's outputs as numpy arrays, and the BatchOut that points into them.
struct BatchArrays {
  explicit BatchArrays(py::ssize_t n)
      : exponents({n, py::ssize_t{4}, py::ssize_t{4}}), reward(n), terminated(n), truncated(n),
        action_mask({n, py::ssize_t{4}}), score(n), moves(n), max_tile(n), moved(n), started(n) {
    out.exponents = exponents.mutable_data();
    out.reward = reward.mutable_data();
    out.terminated = terminated.mutable_data();
    out.truncated = truncated.mutable_data();
    out.action_mask = action_mask.mutable_data();
    out.score = score.mutable_data();
    out.moves = moves.mutable_data();
    out.max_tile = max_tile.mutable_data();
    out.moved = moved.mutable_data();
    out.started = started.mutable_data();
  }
  py::tuple as_tuple() const {
    return py::make_tuple(exponents, reward, terminated, truncated, action_mask, score, moves, max_tile, moved,
                          started);
  }
  py::array_t<uint8_t> exponents;
  py::array_t<double> reward;
  py::array_t<bool> terminated, truncated;
  py::array_t<int8_t> action_mask;
  py::array_t<int64_t> score, moves, max_tile;
  py::array_t<bool> moved, started;
  BatchOut out;
};

void check_batch_input(const py::array& a, const GameBatch& batch, const char* what) {
  if (a.ndim() != 1 || a.shape(0) != batch.size()) {
    throw std::invalid_argument(std::string("GameBatch: ") + what + " must be a 1-D array of " +
                                std::to_string(batch.size()) + " entries (one a game), got " +
                                std::to_string(a.ndim()) + "-D of " + std::to_string(a.size()));
  }
}


// A TransitionBatch step's outputs as numpy arrays (bound as TransitionArrays), and the TransitionOut into them.
struct TransitionArrays {
  explicit TransitionArrays(py::ssize_t n)
      : bits(n), gain(n), moved(n), legal({n, py::ssize_t{4}}), features_before({n, py::ssize_t{kNumFeatures}}),
        features_after({n, py::ssize_t{kNumFeatures}}), score(n), moves(n) {
    out = {bits.mutable_data(), gain.mutable_data(), moved.mutable_data(), legal.mutable_data(),
           features_before.mutable_data(), features_after.mutable_data(), score.mutable_data(), moves.mutable_data()};
  }
  py::array_t<uint64_t> bits;
  py::array_t<int64_t> gain;
  py::array_t<bool> moved, legal;
  py::array_t<double> features_before, features_after;
  py::array_t<int64_t> score, moves;
  TransitionOut out;
};

}  // namespace

Direction direction_from(const py::handle& h) {
  if (py::isinstance<py::str>(h)) return parse_direction(h.cast<std::string>());
  static const py::handle numpy_bool = py::object(py::module_::import("numpy").attr("bool_")).release();
  if (!PyBool_Check(h.ptr()) && !py::isinstance(h, numpy_bool) && PyIndex_Check(h.ptr())) {
    const py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(h.ptr()));
    if (!i) throw py::error_already_set();
    if (i < py::int_(0) || i >= py::int_(kNumDirections)) {
      throw std::invalid_argument("direction " + py::str(i).cast<std::string>() +
                                  " is out of range (0 up, 1 right, 2 down, 3 left)");
    }
    return static_cast<Direction>(i.cast<int>());
  }
  throw std::invalid_argument("a direction is 0..3 or one of up, right, down, left; got " +
                              py::repr(h).cast<std::string>());
}

void bind_game(py::module_& m) {
  m.attr("MAX_BITBOARD_TILE") = int64_t{1} << kMaxExponent;

  m.def("slide", [](const py::array& board, int action) {
    Values out{};
    const int64_t gain = slide_values(values_from(board), to_direction(action), &out);
    return py::make_tuple(array_from(out), gain);
  }, py::arg("board"), py::arg("action"), "Board after sliding (before a tile is added) and the score gained.");
  m.def("to_bits", [](const py::array& board) { return to_board(values_from(board)); }, py::arg("board"));
  m.def("from_bits", [](Board b) { return array_from(to_values(b)); }, py::arg("bits"));
  py::enum_<Direction>(m, "Direction", "The four directions in the original game's order: the game's actions, "
                                       "the touchscreen's gestures, the swipes (int(d) is the action number).")
      .value("UP", kUp)
      .value("RIGHT", kRight)
      .value("DOWN", kDown)
      .value("LEFT", kLeft);
  m.def("parse_direction", &direction_from, py::arg("direction"),
        "A Direction from a Direction, 0..3 or up/right/down/left (any case); ValueError otherwise.");
  m.def("direction_name", [](const py::handle& d) { return std::string(direction_name(direction_from(d))); },
        py::arg("direction"), "'up', 'right', 'down' or 'left' for anything parse_direction accepts.");

  // Heuristics on bitboards (the Python wrapper converts boards).
  m.def("monotonicity", &monotonicity, py::arg("bits"));
  m.def("smoothness", &smoothness, py::arg("bits"));
  m.def("free_tiles", &free_tiles, py::arg("bits"));
  m.def("max_value", &max_value, py::arg("bits"));
  m.def("evaluate", [](Board b, double wm, double ws, double wf, double wx) {
    return evaluate(b, EvalWeights{wm, ws, wf, wx});
  }, py::arg("bits"), py::arg("w_monotonicity") = 1.0, py::arg("w_smoothness") = 0.1,
     py::arg("w_free_tiles") = 2.7, py::arg("w_max_value") = 1.0);
  m.def("expectimax_eval", &expectimax_eval, py::arg("bits"));

  // Vectorised over arrays of bitboards.
  m.def("slide_bits", [](BitsIn bits, py::array_t<int64_t, py::array::c_style | py::array::forcecast> actions) {
    if (bits.ndim() != 1 || actions.ndim() != 1 || bits.shape(0) != actions.shape(0))
      throw std::invalid_argument("slide_bits: bits and actions must be 1-D arrays of the same length");
    const py::ssize_t n = bits.shape(0);
    py::array_t<uint64_t> out(n);
    py::array_t<int64_t> gain(n);
    const uint64_t* b = bits.data();
    const int64_t* a = actions.data();
    for (py::ssize_t i = 0; i < n; ++i) to_direction(static_cast<int>(a[i]));
    uint64_t* o = out.mutable_data();
    int64_t* g = gain.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) {
      uint32_t gi = 0;
      o[i] = slide(b[i], static_cast<int>(a[i]), &gi);
      g[i] = gi;
    }
    return py::make_tuple(out, gain);
  }, py::arg("bits"), py::arg("actions"));
  m.def("legal_mask_bits", [](BitsIn bits) {
    const py::ssize_t n = bits.size();
    py::array_t<bool> out({n, py::ssize_t{4}});
    bool* o = out.mutable_data();
    const uint64_t* b = bits.data();
    for (py::ssize_t i = 0; i < n; ++i) {
      const int mask = legal_mask(b[i]);
      for (int a = 0; a < 4; ++a) o[4 * i + a] = (mask >> a) & 1;
    }
    return out;
  }, py::arg("bits"));
  m.def("exponents_bits", [](BitsIn bits) {
    const py::ssize_t n = bits.size();
    py::array_t<uint8_t> out({n, py::ssize_t{16}});
    uint8_t* o = out.mutable_data();
    const uint64_t* b = bits.data();
    for (py::ssize_t i = 0; i < n; ++i)
      for (int c = 0; c < 16; ++c) o[16 * i + c] = static_cast<uint8_t>(cell(b[i], c));
    return out;
  }, py::arg("bits"));
  m.def("heuristics_bits", [](BitsIn bits) {
    const py::ssize_t n = bits.size();
    py::array_t<double> out({n, py::ssize_t{4}});
    double* o = out.mutable_data();
    const uint64_t* b = bits.data();
    for (py::ssize_t i = 0; i < n; ++i) {
      o[4 * i + 0] = monotonicity(b[i]);
      o[4 * i + 1] = smoothness(b[i]);
      o[4 * i + 2] = free_tiles(b[i]);
      o[4 * i + 3] = max_value(b[i]);
    }
    return out;
  }, py::arg("bits"), "Columns: monotonicity, smoothness, free tiles, max value (exponent).");

  py::class_<Game>(m, "Game")
      .def(py::init<uint64_t>(), py::arg("seed") = 0)
      .def_static("from_bits", &Game::from_board, py::arg("bits"), py::arg("seed") = 0)
      .def("step", [](Game& g, int action) {
        uint32_t gain = 0;
        const bool moved = g.step(to_direction(action), &gain);
        return py::make_tuple(moved, gain);
      }, py::arg("action"))
      .def("spawn", &Game::spawn)
      .def_property_readonly("bits", &Game::board)
      .def_property_readonly("score", &Game::score)
      .def_property_readonly("moves", &Game::moves)
      .def_property_readonly("over", &Game::over)
      .def_property_readonly("legal_mask", &Game::legal)
      .def_property_readonly("max_exponent", &Game::max_exponent)
      .def_property_readonly("reached_2048_at", [](const Game& g) -> py::object {
        if (g.reached_2048_at() < 0) return py::none();
        return py::int_(g.reached_2048_at());
      })
      .def_property("rng_state", [](const Game& g) {
        const auto& s = g.rng().state();
        return py::make_tuple(s[0], s[1], s[2], s[3]);
      }, [](Game& g, std::array<uint64_t, 4> s) { g.rng().set_state(s); })
      .def("copy", [](const Game& g) { return Game(g); });

  py::class_<GameBatch>(m, "GameBatch",
                        "n games stepped together in one call (the vector environment's engine); game i is "
                        "Game(seed) exactly, and a game that ended is started again by the next step from the "
                        "seed given then. Each call returns (exponents n x 4 x 4 uint8, reward, terminated, "
                        "truncated, action_mask n x 4 int8, score, moves, max_tile, moved, started).")
      .def(py::init<int, int>(), py::arg("n"), py::arg("max_steps") = -1)
      .def_property_readonly("size", &GameBatch::size)
      .def_property_readonly("max_steps", &GameBatch::max_steps)
      .def("reset", [](GameBatch& b, BitsIn seeds) {
        check_batch_input(seeds, b, "seeds");
        BatchArrays out(b.size());
        const uint64_t* s = seeds.data();
        for (int i = 0; i < b.size(); ++i) b.reset(i, s[i], out.out);
        return out.as_tuple();
      }, py::arg("seeds"), "Starts every game i as Game(seeds[i]).")
      .def("step", [](GameBatch& b, py::array_t<int64_t, py::array::c_style | py::array::forcecast> actions,
                      BitsIn seeds) {
        check_batch_input(actions, b, "actions");
        check_batch_input(seeds, b, "seeds");
        BatchArrays out(b.size());
        {
          py::gil_scoped_release release;
          b.step(actions.data(), seeds.data(), out.out);
        }
        return out.as_tuple();
      }, py::arg("actions"), py::arg("seeds"),
         "One step of every game; a game that ended on its last step starts as Game(seeds[i]) instead.")
      .def("game", &GameBatch::game, py::arg("i"), py::return_value_policy::copy, "A copy of game i.");

  py::class_<TransitionArrays>(m, "TransitionArrays", "One TransitionBatch step, a row a game.")
      .def_readonly("bits", &TransitionArrays::bits, "uint64: the board after the move and its new tile")
      .def_readonly("gain", &TransitionArrays::gain, "int64: the score the move gained")
      .def_readonly("moved", &TransitionArrays::moved, "bool: the move changed the board")
      .def_readonly("legal", &TransitionArrays::legal, "bool n x 4: the moves that change the board after")
      .def_readonly("features_before", &TransitionArrays::features_before,
                    "float64 n x 4: monotonicity, smoothness, free tiles, max value of the board before")
      .def_readonly("features_after", &TransitionArrays::features_after, "float64 n x 4: the same after")
      .def_readonly("score", &TransitionArrays::score)
      .def_readonly("moves", &TransitionArrays::moves);
  py::class_<TransitionBatch>(m, "TransitionBatch",
                              "n games stepped with chosen actions in one call (the DQN trainer's collector); "
                              "game i is Game(seed) exactly once started; nothing restarts on its own.")
      .def(py::init<int>(), py::arg("n"))
      .def_property_readonly("size", &TransitionBatch::size)
      .def("start", &TransitionBatch::start, py::arg("i"), py::arg("seed"), "Game i becomes Game(seed).")
      .def("set_game", &TransitionBatch::set_game, py::arg("i"), py::arg("game"), "Game i becomes a copy of game.")
      .def("game", &TransitionBatch::game, py::arg("i"), py::return_value_policy::copy, "A copy of game i.")
      .def("step", [](TransitionBatch& b, py::array_t<int64_t, py::array::c_style | py::array::forcecast> actions) {
        if (actions.ndim() != 1 || actions.shape(0) != b.size()) {
          throw std::invalid_argument("TransitionBatch.step: actions must be a 1-D array of " +
                                      std::to_string(b.size()) + " entries (one a game, -1 to sit out)");
        }
        TransitionArrays out(b.size());
        b.step(actions.data(), out.out);
        return out;
      }, py::arg("actions"), "Game i makes move actions[i] (0..3; -1: sits the step out). Returns TransitionArrays.");

  py::class_<ExpectimaxSettings>(m, "ExpectimaxSettings")
      .def(py::init<>())
      .def_readwrite("min_depth", &ExpectimaxSettings::min_depth)
      .def_readwrite("max_depth", &ExpectimaxSettings::max_depth)
      .def_readwrite("prob_cutoff", &ExpectimaxSettings::prob_cutoff)
      .def_readwrite("cache_depth", &ExpectimaxSettings::cache_depth)
      .def_readwrite("time_budget_s", &ExpectimaxSettings::time_budget_s)
      .def_readwrite("extend_nodes", &ExpectimaxSettings::extend_nodes,
                     "a search that evaluated fewer positions is repeated one level deeper (0: never)")
      .def_readwrite("extend_max_depth", &ExpectimaxSettings::extend_max_depth);
  py::class_<Expectimax>(m, "Expectimax")
      .def(py::init<const ExpectimaxSettings&>(), py::arg("settings") = ExpectimaxSettings{})
      .def("search", [](Expectimax& e, Board b) {
        ExpectimaxResult r;
        {
          py::gil_scoped_release release;
          r = e.search(b);
        }
        py::dict d;
        d["action"] = r.action;
        d["value"] = r.value;
        d["values"] = py::make_tuple(r.values[0], r.values[1], r.values[2], r.values[3]);
        d["depth"] = r.depth;
        d["nodes"] = r.nodes;
        return d;
      }, py::arg("bits"));

  m.def("play_random_game", [](uint64_t seed, int max_moves) {
    GameRecord r;
    {
      py::gil_scoped_release release;
      r = play_random_game(seed, max_moves);
    }
    return record_dict(r);
  }, py::arg("seed"), py::arg("max_moves") = -1);
  m.def("play_expectimax_game", [](uint64_t seed, const ExpectimaxSettings& s, int max_moves) {
    GameRecord r;
    {
      py::gil_scoped_release release;
      r = play_expectimax_game(seed, s, max_moves);
    }
    return record_dict(r);
  }, py::arg("seed"), py::arg("settings") = ExpectimaxSettings{}, py::arg("max_moves") = -1);
  m.def("play_random", [](int n_games, uint64_t seed) {
    if (n_games < 0) throw std::invalid_argument("n_games must be >= 0");
    py::gil_scoped_release release;
    return play_random_batch(n_games, seed);
  }, py::arg("n_games"), py::arg("seed") = 0, "Plays n_games random games in C++; returns the number of moves made.");
}

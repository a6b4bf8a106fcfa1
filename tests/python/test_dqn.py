"""The DQN: input bitmap, history, masking, replay memory, training smoke run, checkpoints, determinism,
agent, and what importing the agent pulls in; the batch loop against the single loop (the same
transitions, the same learning iterations up to rounding) and its engine, network and rewards."""

import argparse
import json
import subprocess
import sys

import numpy as np
import pytest
import torch
from baxter2048 import game, stats
from baxter2048._core.game import TransitionBatch
from baxter2048.policy import collect, encoding, greedy, network, reward, train, train_cli
from baxter2048.policy.agent import DQNAgent
from baxter2048.policy.replay import ReplayMemory

torch.set_num_threads(1)

# A tiny run: a few hundred steps, small evaluations, so every test here takes seconds.
TINY = dict(
    steps=300, learning_starts=50, eval_every=150, eval_games=4, checkpoint_every=150, hidden="64,64,64"
)


def tiny_config(**overrides) -> train.DQNConfig:
    return train.DQNConfig(**{**TINY, **overrides})


def test_input_bitmap_is_the_papers_value_by_cell_one_hot_with_history():
    board = np.array([[0, 2, 4, 8], [16, 32, 64, 128], [256, 512, 1024, 2048], [4096, 8192, 16384, 32768]])
    bits = game.to_bits(board)
    boards = np.array([[bits, bits, 0]], np.uint64)  # current, previous, none yet
    actions = np.array([[3, -1]], np.int8)
    x = encoding.encode_boards(boards, actions)
    assert x.shape == (1, encoding.input_size(2, 17)) == (1, 3 * 17 * 16 + 2 * 4)
    states = x[0, : 3 * 272].reshape(3, 17, 16)
    for cell in range(16):  # row v (value 2^v) holds the cells with that tile
        assert states[0, cell, cell] == 1 and states[0, :, cell].sum() == 1
    assert torch.equal(states[0], states[1])
    assert states[2].sum() == 0  # a state before the game began encodes to all zeros
    assert x[0, 816:820].tolist() == [0, 0, 0, 1] and x[0, 820:824].sum() == 0


def test_epsilon_steps_down_every_2000_learning_iterations():
    cfg = train.DQNConfig()
    assert train.epsilon_at(cfg, 0) == 1.0 == train.epsilon_at(cfg, 1999)
    assert train.epsilon_at(cfg, 2000) == pytest.approx(0.95)
    assert train.epsilon_at(cfg, 10**7) == 0.05


def test_replay_memory_of_30000_transitions_fits_in_10_mb_and_stays_bounded():
    rng = np.random.default_rng(0)
    m = ReplayMemory(30_000, 2, rng)
    assert m.nbytes <= 10 * 2**20
    small = ReplayMemory(50, 2, rng)
    b, a = np.ones(3, np.uint64), np.zeros(2, np.int8)
    for i in range(200):
        small.add(b * i, a, 0, float(i), b, a, np.ones(4, bool), False, 0.9)
    assert len(small) == 50 and small.nbytes == ReplayMemory(50, 2, rng).nbytes
    assert small.reward.max() == 199  # new entries replaced old ones


def boards_with_few_legal_moves(n=200, seed=0):
    """Boards from random play near their end, where most moves are illegal."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        g = game.Game(int(rng.integers(2**31)))
        while not g.over:
            legal = g.legal_actions()
            if len(legal) < 4:
                out.append(g.bits)
            g.step(legal[rng.integers(len(legal))])
    return np.array(out[:n], np.uint64)


def test_masking_never_picks_an_illegal_action():
    trainer = train.Trainer(tiny_config(loop="single"), pytest.importorskip("pathlib").Path("/nonexistent/unused.pt"))
    batch = train.Trainer(tiny_config(num_envs=50), pytest.importorskip("pathlib").Path("/nonexistent/unused.pt"))
    bits = boards_with_few_legal_moves()
    legal = game.legal_mask_bits(bits)
    for eps_iterations in (0, 10**6):  # epsilon 1.0 (random) and 0.05 (mostly greedy)
        trainer.learning_iterations = batch.learning_iterations = eps_iterations
        for b, mask in zip(bits, legal, strict=True):
            trainer.history.start(int(b))
            assert mask[trainer.choose_action(mask)]
        for rows in (slice(0, 50), slice(50, 100), slice(100, 150), slice(150, 200)):
            batch.collector.history.start(bits[rows])
            batch.collector.legal[:] = legal[rows]
            chosen = batch.choose_actions(50)
            assert legal[rows][np.arange(50), chosen].all()
    q = torch.randn(len(bits), 4)
    chosen = network.masked_argmax(q, torch.from_numpy(legal)).numpy()
    assert legal[np.arange(len(bits)), chosen].all()


def test_agent_never_makes_an_illegal_move_and_rejects_bad_boards():
    torch.manual_seed(0)
    agent = DQNAgent(network.QNetwork(hidden=(32, 32, 32)))
    g = game.Game(7)
    agent.reset()
    while not g.over:
        moved, _ = g.step(agent.act(g.board))
        assert moved
    with pytest.raises(ValueError, match="game is over"):
        agent.act(g.board)
    with pytest.raises(ValueError, match=r"row 1, column 2"):
        agent.act([[0, 0, 0, 0], [0, 0, 3, 0], [0] * 4, [0] * 4])
    with pytest.raises(ValueError, match="shape"):
        agent.act(np.zeros((3, 3)))
    # 65536 (beyond the bitboard) is representable in the 17-value input
    big = np.array([[65536, 2, 0, 0], [0] * 4, [0] * 4, [0] * 4])
    assert agent.act(big) in (1, 2, 3)


def test_symmetric_views_commute_with_the_game_rules():
    """slide(view_k(b), ACTION_IMAGE[k][a]) == view_k(slide(b, a)) for all 8 symmetries and 4 moves, on
    the engine's own boards, and the 8 views of a board with distinct tiles are 8 different boards."""
    rng = np.random.default_rng(0)
    boards = [game.Game(int(s)).board for s in rng.integers(1 << 30, size=5)]
    boards += [2 ** rng.integers(1, 8, size=(4, 4)) * (rng.random((4, 4)) < 0.6) for _ in range(40)]

    def view(board, k):
        e = np.asarray(board, np.int64).reshape(1, 1, 16)
        return encoding.symmetric_view(e, np.zeros((1, 0), np.int64), np.array([k]))[0].reshape(4, 4)

    for b in boards:
        for k in range(8):
            for a in range(4):
                moved, gain = game.slide(b, a)
                moved_view, gain_view = game.slide(view(b, k), int(encoding.ACTION_IMAGE[k][a]))
                assert np.array_equal(moved_view, view(moved, k)) and gain_view == gain, (k, a)
    distinct = 2 ** np.arange(1, 17).reshape(4, 4)
    assert len({view(distinct, k).tobytes() for k in range(8)}) == 8
    # history actions map with the board; "no action yet" (-1) stays -1
    _, acts = encoding.symmetric_view(np.zeros((2, 3, 16), np.int64), np.array([[0, -1], [3, 1]]), np.array([1, 4]))
    assert acts.tolist() == [[1, -1], [1, 3]]


def test_symmetry_augmented_training_runs_and_differs(tmp_path):
    _, plain = final_weights(tmp_path, "plain", seed=6)
    trainer, augmented = final_weights(tmp_path, "aug", seed=6, symmetry_augment=True)
    assert not all(torch.equal(x, y) for x, y in zip(plain, augmented, strict=True))
    assert all(torch.isfinite(p).all() for p in augmented)


def test_linear_lr_schedule_decays_to_the_final_rate_and_constant_stays(tmp_path):
    linear, _ = final_weights(tmp_path, "linear", seed=7, lr_schedule="linear", learning_rate_final=1e-6)
    constant, _ = final_weights(tmp_path, "constant", seed=7)
    cfg = linear.cfg
    assert linear.optimizer.param_groups[0]["lr"] == pytest.approx(cfg.learning_rate_final, rel=1e-9)
    linear.set_learning_rate(cfg.steps // 2)  # halfway: halfway between the rates
    mid = 0.5 * (cfg.learning_rate + cfg.learning_rate_final)
    assert linear.optimizer.param_groups[0]["lr"] == pytest.approx(mid, rel=1e-9)
    assert constant.optimizer.param_groups[0]["lr"] == constant.cfg.learning_rate
    with pytest.raises(ValueError, match="lr_schedule"):
        train.DQNConfig(lr_schedule="cosine").validate()


@pytest.mark.parametrize("loop", ["batch", "single"])
def test_smoke_training_writes_weights_curve_checkpoint_and_log(tmp_path, loop):
    out = tmp_path / "run" / "dqn.pt"
    result = train.train(tiny_config(loop=loop), out, progress=False)
    assert result["steps"] == 300 and result["learning_iterations"] == 251
    assert (tmp_path / "run" / "learning_curve.png").stat().st_size > 1000
    assert (tmp_path / "run" / "checkpoint.pt").is_file()
    assert len((tmp_path / "run" / "log.jsonl").read_text().splitlines()) == 2
    agent = DQNAgent.load(out)
    assert agent.act(game.Game(1).board) in range(4)
    assert out.stat().st_size < 1_000_000


def final_weights(tmp_path, name, **overrides):
    trainer = train.Trainer(tiny_config(**overrides), tmp_path / name / "dqn.pt")
    (tmp_path / name).mkdir()
    trainer.run(progress=False)
    return trainer, [p.detach().clone() for p in trainer.online.parameters()]


@pytest.mark.parametrize("loop", ["batch", "single"])
def test_training_is_deterministic_under_a_seed(tmp_path, loop):
    _, a = final_weights(tmp_path, "a", seed=3, loop=loop)
    _, b = final_weights(tmp_path, "b", seed=3, loop=loop)
    _, c = final_weights(tmp_path, "c", seed=4, loop=loop)
    assert all(torch.equal(x, y) for x, y in zip(a, b, strict=True))
    assert not all(torch.equal(x, y) for x, y in zip(a, c, strict=True))


@pytest.mark.parametrize("loop", ["batch", "single"])
def test_checkpoint_round_trip_resumes_bit_for_bit(tmp_path, loop):
    options = dict(seed=5, n_step=3, double_dqn=True, loop=loop)  # 150 steps: 18 batches of 8, then one of 6
    straight, w_straight = final_weights(tmp_path, "straight", **options)
    half = train.Trainer(tiny_config(steps=150, **options), tmp_path / "half" / "dqn.pt")
    (tmp_path / "half").mkdir()
    half.run(progress=False)
    resumed = train.Trainer(tiny_config(**options), tmp_path / "half" / "dqn.pt")
    resumed.load_checkpoint(tmp_path / "half" / "checkpoint.pt")
    assert resumed.step == 150 and len(resumed.memory) == len(half.memory)
    resumed.run(progress=False)
    assert all(torch.equal(x, p) for x, p in zip(w_straight, resumed.online.parameters(), strict=True))
    assert resumed.log["episodes"] == straight.log["episodes"]
    assert resumed.episode == straight.episode
    if loop == "batch":
        assert resumed.collector.episodes_started == straight.collector.episodes_started
        assert np.array_equal(resumed.collector.history.states, straight.collector.history.states)
    with pytest.raises(ValueError, match="gamma"):
        train.Trainer(tiny_config(**{**options, "gamma": 0.5}), tmp_path / "x.pt").load_checkpoint(
            tmp_path / "half" / "checkpoint.pt"
        )
    other = "single" if loop == "batch" else "batch"
    with pytest.raises(ValueError, match=f"loop={loop!r}"):
        train.Trainer(tiny_config(**{**options, "loop": other}), tmp_path / "x.pt").load_checkpoint(
            tmp_path / "half" / "checkpoint.pt"
        )


def test_a_checkpoint_from_before_the_batch_loop_resumes_with_the_single_loop(tmp_path):
    half = train.Trainer(tiny_config(steps=150, loop="single"), tmp_path / "half" / "dqn.pt")
    (tmp_path / "half").mkdir()
    half.run(progress=False)
    path = tmp_path / "half" / "checkpoint.pt"
    state = torch.load(path, weights_only=True)
    del state["config"]["loop"], state["config"]["num_envs"]  # what a checkpoint written before them holds
    torch.save(state, path)
    with pytest.raises(ValueError, match="loop='single'"):
        train.Trainer(tiny_config(), tmp_path / "x.pt").load_checkpoint(path)
    resumed = train.Trainer(tiny_config(loop="single"), tmp_path / "x.pt")
    resumed.load_checkpoint(path)
    assert resumed.step == 150


def test_corrupt_or_missing_weights_give_an_error_naming_the_file(tmp_path):
    bad = tmp_path / "broken.pt"
    bad.write_bytes(b"\x80\x02 this is not a torch file")
    with pytest.raises(ValueError, match="broken.pt"):
        DQNAgent.load(bad)
    with pytest.raises(FileNotFoundError, match="missing.pt"):
        DQNAgent.load(tmp_path / "missing.pt")
    other = tmp_path / "other.pt"
    torch.save({"hello": torch.zeros(1)}, other)
    with pytest.raises(ValueError, match="other.pt"):
        DQNAgent.load(other)


def test_shipped_weights_load_and_play():
    assert network.SHIPPED_WEIGHTS.is_file(), "python/baxter2048/assets/dqn.pt is not shipped"
    assert network.SHIPPED_WEIGHTS.stat().st_size < 2 * 2**20
    agent = DQNAgent.load()
    assert agent.network.hidden == (500, 500, 500) and agent.network.history == 2
    assert agent.network.num_values == 17
    g = game.Game(11)
    agent.reset()
    for _ in range(30):
        assert g.step(agent.act(g.board))[0]


def test_greedy_evaluation_reports_reach_rates_with_intervals():
    torch.manual_seed(0)
    net = network.QNetwork(hidden=(16, 16, 16))
    s = greedy.summarize_games(greedy.play_greedy_games(net, range(20)))
    assert s["games"] == 20
    r = s["reach"]
    assert 1.0 >= r["64"]["rate"] >= r["128"]["rate"] >= r["256"]["rate"] >= 0.0
    lo, hi = r["128"]["ci95"]
    assert lo <= r["128"]["rate"] <= hi
    assert (lo, hi) == stats.wilson(round(20 * r["128"]["rate"]), 20)  # the one interval every report uses


def test_batched_greedy_games_play_the_agents_moves():
    """The validation's batched games and the agent's one-at-a-time games read the same history: the
    same network gives the same games."""
    torch.manual_seed(1)
    net = network.QNetwork(hidden=(16, 16, 16)).eval()
    records = greedy.play_greedy_games(net, range(5, 13))
    agent = DQNAgent(net)
    for r in records:
        g, first = game.Game(r["seed"]), stats.FirstReach()
        agent.reset()
        first.update(g.max_tile, g.moves)
        while not g.over:
            g.step(agent.act(g.board))
            first.update(g.max_tile, g.moves)
        assert (g.score, g.moves, g.max_tile) == (r["score"], r["moves"], r["max_tile"]), r["seed"]
        assert first.moves == r["first_reach"]


def test_history_keeps_the_last_pairs_newest_first():
    h = encoding.History(2, 2)
    h.start([10, 20])
    h.push([3, 1], [11, 21])
    h.push([0], [12], rows=[0])  # only game 0 moves
    assert h.states.tolist() == [[12, 11, 10], [21, 20, 0]]
    assert h.actions.tolist() == [[0, 3], [1, -1]]
    assert h.present().tolist() == [[True, True, True], [True, True, False]]
    rows = encoding.History(1, 1, (16,), np.int64, none=-1)
    rows.start(np.arange(16))
    assert rows.present().tolist() == [[True, False]]
    none = encoding.History(1, 0)  # no history: the current state alone
    none.start([5])
    none.push([2], [6])
    assert none.states.tolist() == [[6]] and none.actions.shape == (1, 0)


def test_importing_the_agent_leaves_out_the_trainer():
    """What the robot imports: the policy, not the replay memory, the trainer or matplotlib."""
    code = (
        "import sys, baxter2048.policy, baxter2048.policy.agent\n"
        "heavy = [m for m in ('baxter2048.policy.train', 'baxter2048.policy.replay', 'baxter2048.policy.reward',"
        " 'baxter2048.policy.curves', 'matplotlib') if m in sys.modules]\n"
        "print(heavy)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def train_dqn_command(argv) -> int:
    """`baxter2048 train-dqn ARGV` through this module's add_arguments/run (as cli.py dispatches it)."""
    parser = argparse.ArgumentParser(prog="baxter2048 train-dqn")
    train_cli.add_arguments(parser)
    return train_cli.run(parser.parse_args(argv))


def test_cli_train_dqn(tmp_path, capsys):
    out = tmp_path / "cli" / "dqn.pt"
    summary = tmp_path / "summary.json"
    argv = [
        "--steps",
        "120",
        "--learning-starts",
        "40",
        "--eval-every",
        "120",
        "--eval-games",
        "3",
        "--hidden",
        "32,32,32",
        "--final-eval-games",
        "5",
        "--no-progress",
        "--out",
        str(out),
        "--json",
        str(summary),
        "--double-dqn",
        "true",
    ]
    assert train_dqn_command(argv) == 0
    data = json.loads(summary.read_text())
    assert data["steps"] == 120 and data["final_evaluation"]["games"] == 5
    assert train_dqn_command(["--target", "300", "--out", str(out), "--no-progress"]) == 2
    assert "power of two" in capsys.readouterr().err


# -- the batch loop ------------------------------------------------------------------------------------
def engine_boards(n=40, seed=0):
    """uint64[n, 3] histories of real boards (some with states missing, as at a game's start)."""
    rng = np.random.default_rng(seed)
    out = np.array([[game.Game(int(s)).bits for s in rng.integers(1 << 30, size=3)] for _ in range(n)], np.uint64)
    out[::5, 1:] = 0
    out[1::5, 2] = 0
    return out


def test_active_inputs_are_the_ones_of_the_bitmap():
    boards = engine_boards()
    actions = np.random.default_rng(1).integers(-1, 4, size=(len(boards), 2)).astype(np.int8)
    symmetry = np.random.default_rng(2).integers(8, size=len(boards))
    for k in (None, symmetry):
        x = encoding.encode_boards(boards, actions, 17, k)
        ones = encoding.active_inputs(boards, actions, 17, k)
        assert torch.equal(ones.dense(x.shape[1]), x)
        assert torch.equal(ones.block(7, 19).dense(x.shape[1]), x[7:19])
        assert torch.equal(ones.block(30, 40).dense(x.shape[1]), x[30:])
        assert len(ones.columns) == int(x.sum())


def test_one_hot_network_is_the_qnetwork_read_at_its_inputs_ones():
    torch.manual_seed(0)
    net = network.QNetwork(hidden=(64, 32, 16))
    twin = network.OneHotQNetwork(net)
    boards = engine_boards()
    actions = np.random.default_rng(1).integers(-1, 4, size=(len(boards), 2)).astype(np.int8)
    q, q_twin = net(encoding.encode_boards(boards, actions)), twin(encoding.active_inputs(boards, actions))
    assert torch.allclose(q, q_twin, atol=1e-6) and not torch.equal(q, torch.zeros_like(q))
    (q**2).sum().backward()
    (q_twin**2).sum().backward()
    assert torch.allclose(net.layers[0].weight.grad, twin.table.grad.t(), atol=1e-6)
    assert torch.allclose(net.layers[2].weight.grad, twin.rest[1].weight.grad, atol=1e-6)
    with torch.no_grad():
        twin.table.add_(1.0)
    back = twin.copy_to(network.QNetwork(hidden=(64, 32, 16)))
    assert torch.equal(back.layers[0].weight, net.layers[0].weight + 1.0)
    rest = zip(back.layers[1:].parameters(), net.layers[1:].parameters(), strict=True)
    assert all(torch.equal(a, b) for a, b in rest)
    twin.load_network(net)
    assert torch.equal(twin.table.t(), net.layers[0].weight)


def test_transition_batch_steps_each_game_as_the_single_game_of_its_seed():
    seeds = [3, 2**40 + 7, 99]
    batch, singles = TransitionBatch(3), [game.Game(s) for s in seeds]
    for i, s in enumerate(seeds):
        batch.start(i, s)
    rng = np.random.default_rng(0)
    for turn in range(60):
        actions = np.array([g.legal_actions()[rng.integers(len(g.legal_actions()))] if not g.over else -1
                            for g in singles])
        actions[turn % 3] = -1  # one game sits each step out
        before = np.array([g.bits for g in singles], np.uint64)
        out = batch.step(actions)
        gains = [g.step(int(a))[1] if a >= 0 else 0 for g, a in zip(singles, actions, strict=True)]
        after = np.array([g.bits for g in singles], np.uint64)
        assert np.array_equal(out.bits, after) and out.gain.tolist() == gains
        assert np.array_equal(out.moved, actions >= 0)
        assert np.array_equal(out.legal, game.legal_mask_bits(after))
        assert np.array_equal(out.features_before, game.heuristics_bits(before))
        assert np.array_equal(out.features_after, game.heuristics_bits(after))
        assert out.score.tolist() == [g.score for g in singles] and out.moves.tolist() == [g.moves for g in singles]
    with pytest.raises(ValueError, match="game 1's action 7"):
        batch.step(np.array([0, 7, 0]))
    with pytest.raises(ValueError, match="1-D array of 3"):
        batch.step(np.array([0, 1]))


@pytest.mark.parametrize("shaping", ["state", "potential", "none"])
def test_step_rewards_are_step_reward_for_many_steps(shaping):
    cfg = train.DQNConfig(shaping=shaping, score_reward=0.7, loss_penalty=2.0, target=64)
    rng = np.random.default_rng(0)
    before, after = engine_boards(60).reshape(-1)[:90], engine_boards(60, seed=1).reshape(-1)[:90]
    before, after = before[before != 0][:50], after[after != 0][:50]
    gain = rng.integers(0, 300, size=50)
    reached, lost, terminal = (rng.random((3, 50)) < 0.3)
    many = reward.step_rewards(cfg, game.heuristics_bits(before), game.heuristics_bits(after), gain, reached, lost,
                               terminal)
    one = [reward.step_reward(cfg, int(b), int(a), int(g), bool(r), bool(lo), bool(t))
           for b, a, g, r, lo, t in zip(before, after, gain, reached, lost, terminal, strict=True)]
    assert np.allclose(many, one, rtol=1e-12, atol=1e-12) and len(set(np.round(one, 9))) > 10


def memory_arrays(m):
    return {name: getattr(m, name)[: len(m)].copy() for name in m.ARRAYS}


@pytest.mark.parametrize("n_step", [1, 3])
def test_with_one_game_and_no_learning_the_batch_loop_stores_the_single_loops_transitions(tmp_path, n_step):
    """Exploring (epsilon 1), one game: the same generator draws, so the same episodes, moves, rewards,
    n-step returns and episode ends, transition for transition (the goal tile 64 ends many episodes)."""
    options = dict(steps=600, learning_starts=10**6, target=64, n_step=n_step, shaping="potential", score_reward=1.0,
                   loss_penalty=1.0, replay_size=400, eval_every=600, checkpoint_every=600, eval_games=2)
    runs = {}
    for loop in ("single", "batch"):
        trainer = train.Trainer(tiny_config(loop=loop, num_envs=1, **options), tmp_path / loop / "dqn.pt")
        (tmp_path / loop).mkdir()
        trainer.run(progress=False)
        runs[loop] = trainer
    single, batch = runs["single"], runs["batch"]
    assert len(single.log["episodes"]) > 5 and single.log["episodes"] == batch.log["episodes"]
    a, b = memory_arrays(single.memory), memory_arrays(batch.memory)
    assert len(single.memory) == 400  # full: the random replacement drew the same entries too
    for name in a:
        assert np.array_equal(a[name], b[name]), name


def test_with_one_game_the_batch_loop_learns_as_the_single_loop_up_to_rounding(tmp_path):
    options = dict(steps=120, learning_starts=60, symmetry_augment=True, lr_schedule="linear", num_envs=1,
                   eval_every=120, checkpoint_every=120, eval_games=2, target_update_every=25)
    runs = {}
    for loop in ("single", "batch"):
        trainer = train.Trainer(tiny_config(loop=loop, **options), tmp_path / loop / "dqn.pt")
        (tmp_path / loop).mkdir()
        trainer.run(progress=False)
        runs[loop] = trainer
    single = runs["single"].online
    batch = runs["batch"].online.copy_to(network.QNetwork(hidden=(64, 64, 64)))
    assert runs["single"].learning_iterations == runs["batch"].learning_iterations == 61
    for p, q in zip(single.parameters(), batch.parameters(), strict=True):
        assert torch.allclose(p, q, atol=1e-5)
    torch.manual_seed(0)  # the trainers' initial weights
    start = network.QNetwork(hidden=(64, 64, 64))
    moved = (single.layers[2].weight - start.layers[2].weight).abs().max()
    assert moved > 1e-4  # it did learn: the two agree on weights that changed


def test_the_batch_loops_games_are_the_engines_games_of_their_episode_seeds(tmp_path):
    trainer = train.Trainer(tiny_config(num_envs=4, learning_starts=10**6, steps=400, target=64), tmp_path / "x.pt")
    for _ in range(100):
        trainer.batch_steps()
    c = trainer.collector
    assert c.episodes_started > 8 and sorted(c.episode.tolist()) == sorted(set(c.episode.tolist()))
    for i in range(4):
        g = game.Game(trainer.episode_seed(int(c.episode[i])))
        for a in c.episode_actions[i]:
            assert g.step(a)[0]
        assert g.bits == int(c.history.states[i, 0])
    assert isinstance(c, collect.BatchCollector)

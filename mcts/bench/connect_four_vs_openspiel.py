#!/usr/bin/env python3
"""Connect four: the engine's `connect_four` example against OpenSpiel's MCTS.

Plays `--games` games (default 100), the engine starting the even-numbered ones, between the
engine binary (spoken to through its line protocol) and `pyspiel.MCTSBot` with a
random-rollout evaluator (one rollout per leaf) and its solver on, both at `--simulations`
simulations per move (default 1000) and the same UCT constant (default 2). Prints the
engine's wins, draws and losses and the median time per move of each side (the engine's
time is measured around its `go` round trip, pipe included).

OpenSpiel is a benchmark dependency only:

    python3 -m venv target/venv && target/venv/bin/pip install open_spiel
    cargo build --release -p msmcts-engine --example connect_four
    target/venv/bin/python mcts/bench/connect_four_vs_openspiel.py
"""

import argparse
import statistics
import subprocess
import time

import pyspiel


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engine", default="target/release/examples/connect_four")
    ap.add_argument("--games", type=int, default=100)
    ap.add_argument("--simulations", type=int, default=1000)
    ap.add_argument("--uct-c", type=float, default=2.0)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    game = pyspiel.load_game("connect_four")
    evaluator = pyspiel.RandomRolloutEvaluator(1, args.seed)
    bot = pyspiel.MCTSBot(game, evaluator, args.uct_c, args.simulations, 1000, True, args.seed, False)
    engine = subprocess.Popen(
        [args.engine, "--iterations", str(args.simulations), "--seed", str(args.seed),
         "--uct-c", str(args.uct_c)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)

    wdl = [0, 0, 0]
    engine_times, openspiel_times = [], []
    for g in range(args.games):
        engine_player = 0 if g % 2 == 0 else 1
        state = game.new_initial_state()
        moves = []
        while not state.is_terminal():
            if state.current_player() == engine_player:
                t0 = time.perf_counter()
                engine.stdin.write("position " + " ".join(map(str, moves)) + "\ngo\n")
                engine.stdin.flush()
                reply = engine.stdout.readline().split()
                engine_times.append(time.perf_counter() - t0)
                if len(reply) != 2 or reply[0] != "bestmove":
                    raise SystemExit(f"engine answered {reply!r}")
                action = int(reply[1])
                if action not in state.legal_actions():
                    raise SystemExit(f"engine played illegal {action} after {moves}")
            else:
                t0 = time.perf_counter()
                action = bot.step(state)
                openspiel_times.append(time.perf_counter() - t0)
            state.apply_action(action)
            moves.append(action)
        ours = state.returns()[engine_player]
        wdl[0 if ours > 0 else 1 if ours == 0 else 2] += 1
        print(f"game {g + 1}: engine {'first' if engine_player == 0 else 'second'}, "
              f"{'win' if ours > 0 else 'draw' if ours == 0 else 'loss'} in {len(moves)} moves",
              flush=True)
    engine.stdin.write("quit\n")
    engine.stdin.flush()
    engine.wait()
    print(f"engine: {wdl[0]} wins, {wdl[1]} draws, {wdl[2]} losses over {args.games} games "
          f"({args.simulations} simulations per move)")
    print(f"median time per move: engine {statistics.median(engine_times) * 1e3:.2f} ms, "
          f"OpenSpiel MCTSBot {statistics.median(openspiel_times) * 1e3:.2f} ms")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""A dependency-free Python client for `mimic serve` (standard library only).

    from serve_client import MimicEnv
    with MimicEnv("reacher-v4", mimic="build/mimic") as env:
        obs = env.reset(seed=0)
        for _ in range(env.spec["max_steps"]):
            obs, reward, terminated, truncated, info = env.step(env.expert())
            if terminated or truncated:
                break

The protocol is one JSON object per line each way (README, "mimic serve"). Replies carry
numbers with 17 significant digits, so floats round-trip exactly through Python's float.

Run as a script it drives one env end to end: `python3 examples/serve_client.py --mimic build/mimic
--env reacher --episodes 3` (add --self-test to check the protocol against the server).
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys


class MimicError(RuntimeError):
    """An {"ok": false, "error": ...} reply."""


class MimicEnv:
    """One env served by a `mimic serve` subprocess, with a Gymnasium-like API."""

    def __init__(self, env, mimic="mimic", extra_args=()):
        self._proc = subprocess.Popen(
            [mimic, "serve", "--env", env, *extra_args],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
        self.spec = self.request({"cmd": "spec"})

    def request(self, message):
        """Sends one request and returns the reply dict; raises MimicError on {"ok": false}."""
        reply = self.raw(json.dumps(message))
        if not reply.get("ok"):
            raise MimicError(reply.get("error", "no error message"))
        return reply

    def raw(self, line):
        """Sends one raw line (no validation) and returns the parsed reply."""
        if self._proc.poll() is not None:
            raise MimicError("mimic serve exited with status %d" % self._proc.returncode)
        self._proc.stdin.write(line + "\n")
        self._proc.stdin.flush()
        reply = self._proc.stdout.readline()
        if not reply:
            raise MimicError("mimic serve closed its output")
        return json.loads(reply)

    def reset(self, seed=None):
        msg = {"cmd": "reset"}
        if seed is not None:
            msg["seed"] = int(seed)
        return self.request(msg)["obs"]

    def step(self, action):
        r = self.request({"cmd": "step", "action": [float(a) for a in action]})
        return r["obs"], r["reward"], r["terminated"], r["truncated"], r["info"]

    def get_state(self):
        r = self.request({"cmd": "get_state"})
        r.pop("ok")
        return r

    def set_state(self, qpos, qvel, goal=None):
        msg = {"cmd": "set_state", "qpos": list(qpos), "qvel": list(qvel)}
        if goal is not None:
            msg["goal"] = list(goal)
        return self.request(msg)["obs"]

    def expert(self):
        return self.request({"cmd": "expert"})["action"]

    def close(self):
        if self._proc.poll() is None:
            try:
                self.request({"cmd": "close"})
            finally:
                self._proc.stdin.close()
                self._proc.wait(timeout=30)
        return self._proc.returncode

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def run_episodes(env, episodes, seed, use_expert):
    rng = random.Random(seed)
    for k in range(episodes):
        obs = env.reset(seed=seed + k)
        total, steps, info = 0.0, 0, {}
        while True:
            if use_expert and env.spec.get("has_expert"):
                action = env.expert()
            else:
                action = [rng.uniform(lo, hi) for lo, hi in zip(env.spec["act_low"], env.spec["act_high"])]
            obs, reward, terminated, truncated, info = env.step(action)
            total += reward
            steps += 1
            if terminated or truncated:
                break
        print("episode %d: steps %d, return %.6f, success %s" % (k, steps, total, info.get("success")))


def self_test(mimic, name):
    """Checks the protocol end to end; raises AssertionError on the first mismatch."""
    with MimicEnv(name, mimic=mimic) as env:
        spec = env.spec
        assert spec["env"] == name and spec["obs_dim"] > 0 and spec["act_dim"] == len(spec["act_low"])
        obs_a = env.reset(seed=123)
        assert len(obs_a) == spec["obs_dim"]
        state = env.get_state()
        assert len(state["qpos"]) == spec["nq"] and len(state["qvel"]) == spec["nv"]
        assert ("goal" in state) == spec["has_goal"]
        actions = [[0.5 * math.sin(0.3 * t + j) * hi for j, hi in enumerate(spec["act_high"])] for t in range(10)]
        first = [env.step(a) for a in actions]
        # Same seed, same actions: the same numbers, exactly (17-digit replies round-trip).
        assert env.reset(seed=123) == obs_a
        assert [env.step(a) for a in actions] == first
        # set_state back to the reset state and replay: again exactly the same.
        env.set_state(state["qpos"], state["qvel"], state.get("goal"))
        assert [env.step(a)[0] for a in actions] == [f[0] for f in first]
        # Errors are replies, and the server keeps serving.
        for bad in ["{oops", json.dumps({"cmd": "warp"}), json.dumps({"cmd": "step", "action": [0.0] * 99})]:
            reply = env.raw(bad)
            assert reply["ok"] is False and reply["error"], reply
        assert env.reset(seed=123) == obs_a
        if spec["has_expert"]:
            assert len(env.expert()) == spec["act_dim"]
        assert env.close() == 0
    print("self-test %s: ok" % name)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mimic", default=os.environ.get("MIMIC", "mimic"), help="path of the mimic binary")
    ap.add_argument("--env", help="env name (default: every env with --self-test, else the first)")
    ap.add_argument("--episodes", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--random", action="store_true", help="random actions instead of the expert")
    ap.add_argument("--self-test", action="store_true", help="check the protocol (exit 77 when no env is built)")
    args = ap.parse_args()
    names = subprocess.run([args.mimic, "envs", "--names"], check=True, capture_output=True,
                           text=True).stdout.split()
    if args.env:
        names = [args.env]
    if not names:
        print("no env is built into %s yet" % args.mimic)
        return 77
    if args.self_test:
        for name in names:
            self_test(args.mimic, name)
        return 0
    with MimicEnv(names[0], mimic=args.mimic) as env:
        run_episodes(env, args.episodes, args.seed, not args.random)
    return 0


if __name__ == "__main__":
    sys.exit(main())

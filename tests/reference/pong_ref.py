#!/usr/bin/env python3
"""An independent implementation of docs/game.md §1.4 (one step of the pongsearch game) in plain
Python double precision, written from the text of the spec, not from the Rust code.

It reads the same JSON document as `pongsearch simulate` (a complete config, or a preset name
or {"preset": ...} with overrides; a "state"; "actions") and prints one JSON line per step.
The Rust integration test `crates/pong-cli/tests/simulate_reference.rs` feeds both the same
inputs and compares every number exactly.
"""
import json
import sys

PRESETS = {
    "small": dict(width=380, height=180, rackets=1, racket_width=50, racket_speed=10,
                  balls=1, ball_radius=5, vx_range=[-5, 5], vy_range=[1, 5],
                  hit_cap=15, max_steps=100000),
}
PRESETS["large"] = dict(PRESETS["small"], width=1000, height=800, racket_width=120)
PRESETS["double"] = dict(PRESETS["small"], rackets=2, width=480)
PRESETS["double-2ball"] = dict(PRESETS["double"], balls=2)


def load_config(c):
    if isinstance(c, str):
        return dict(PRESETS[c])
    c = dict(c)
    base = dict(PRESETS[c.pop("preset")]) if "preset" in c else {}
    base.update(c)
    return base


def step(cfg, st, a):
    W, H = float(cfg["width"]), float(cfg["height"])
    w, r, v = float(cfg["racket_width"]), float(cfg["ball_radius"]), float(cfg["racket_speed"])
    m = len(st["rackets"])
    # 1. rackets
    for i in range(m):
        d = (a // 3 ** i) % 3
        c = st["rackets"][i] + v * (d - 1)
        st["rackets"][i] = min(max(c, w / 2), W - w / 2)
    # 2. collision
    for i in range(m):
        for j in range(i + 1, m):
            if abs(st["rackets"][i] - st["rackets"][j]) < w:
                st["steps"] += 1
                return -100.0, True, False
    reward, terminated = 0.0, False
    for b in st["balls"]:
        # 3. ball
        b["x"] = b["x"] + b["vx"]
        if b["x"] < r:
            b["x"] = 2 * r - b["x"]
            b["vx"] = -b["vx"]
        elif b["x"] > W - r:
            b["x"] = 2 * (W - r) - b["x"]
            b["vx"] = -b["vx"]
        b["y"] = b["y"] + b["vy"]
        if b["y"] < r:
            b["y"] = 2 * r - b["y"]
            b["vy"] = -b["vy"]
        # 4. floor
        if b["vy"] > 0 and b["y"] >= H - r:
            if any(abs(b["x"] - c) <= w / 2 + r for c in st["rackets"]):
                b["y"] = 2 * (H - r) - b["y"]
                b["vy"] = -b["vy"]
                reward += 100.0
                st["hits"] += 1
            else:
                terminated = True
                reward += -min(abs(c - b["x"]) for c in st["rackets"]) * 100 / W
    # 5. counters
    st["steps"] += 1
    truncated = (not terminated) and (st["hits"] >= cfg["hit_cap"] or st["steps"] >= cfg["max_steps"])
    return reward, terminated, truncated


def main():
    doc = json.load(sys.stdin)
    cfg = load_config(doc["config"])
    st = doc["state"]
    for k in ("x", "y", "vx", "vy"):
        for b in st["balls"]:
            b[k] = float(b[k])
    st["rackets"] = [float(c) for c in st["rackets"]]
    st.setdefault("hits", 0)
    st.setdefault("steps", 0)
    for a in doc["actions"]:
        reward, term, trunc = step(cfg, st, a)
        print(json.dumps({"state": st, "reward": reward, "terminated": term, "truncated": trunc}))
        if term or trunc:
            break


if __name__ == "__main__":
    main()

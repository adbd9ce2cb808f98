#!/usr/bin/env python3
"""An independent implementation of docs/game.md §1.4 and §1.8 (one step of the pongsearch game,
with friction, air resistance and wind) in plain Python double precision, written from the text
of the spec, not from the Rust code.

It reads the same JSON document as `pongsearch simulate` (a complete config, or a preset name
or {"preset": ...} with overrides; a "state"; "actions") and prints one JSON line per step.
The Rust integration test `crates/pong-cli/tests/simulate_reference.rs` feeds both the same
inputs and compares every number exactly.
"""
import json
import math
import sys

M64 = (1 << 64) - 1
GAMMA = 0x9E3779B97F4A7C15
PHYSICS_OFF = dict(friction=0.0, air_resistance=0.0, wind=0.0, wind_vertical=0.0,
                   wind_process="gusts", wind_change=0.02)
WINDY = dict(friction=0.5, air_resistance=0.0005, wind=0.2, wind_vertical=0.2,
             wind_process="gusts", wind_change=0.05)

PRESETS = {
    "small": dict(width=380, height=180, rackets=1, racket_width=50, racket_speed=10,
                  balls=1, ball_radius=5, vx_range=[-5, 5], vy_range=[1, 5],
                  hit_cap=15, max_steps=100000),
}
PRESETS["large"] = dict(PRESETS["small"], width=1000, height=800, racket_width=120)
PRESETS["double"] = dict(PRESETS["small"], rackets=2, width=480)
PRESETS["double-2ball"] = dict(PRESETS["double"], balls=2)
for _name in ("small", "double", "double-2ball"):
    PRESETS[_name + "-windy"] = dict(PRESETS[_name], **WINDY)


def mix(z):
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
    return z ^ (z >> 31)


def draw(key, i):
    return mix((key + (i + 1) * GAMMA) & M64)


def gate(z):
    return (z >> 11) * 2.0 ** -53


def kick(z):
    return (z >> 11) * 2.0 ** -52 - 1.0


def clamp(v, lo, hi):
    return lo if v < lo else hi if v > hi else v


def load_config(c):
    if isinstance(c, str):
        return dict(PHYSICS_OFF, **PRESETS[c])
    c = dict(c)
    base = dict(PRESETS[c.pop("preset")]) if "preset" in c else {}
    base.update(c)
    return dict(PHYSICS_OFF, **base)


def windy(cfg):
    return cfg["wind"] > 0 or cfg["wind_vertical"] > 0


def move_wind(cfg, st, key):
    """Rule 0 of §1.8: the wind of frame t = steps."""
    t = st["steps"]
    g0, ux, uy = gate(draw(key, 3 * t)), kick(draw(key, 3 * t + 1)), kick(draw(key, 3 * t + 2))
    p = float(cfg["wind_change"])
    q = 1.0 - p
    for c, sigma, u in ((0, float(cfg["wind"]), ux), (1, float(cfg["wind_vertical"]), uy)):
        if sigma <= 0:
            continue
        if cfg["wind_process"] == "gusts":
            if g0 < p:
                st["wind"][c] = (sigma * math.sqrt(3.0)) * u
        else:
            st["wind"][c] = q * st["wind"][c] + (sigma * math.sqrt(3.0 * (1.0 - q * q))) * u


def step(cfg, st, a, key):
    W, H = float(cfg["width"]), float(cfg["height"])
    w, r, v = float(cfg["racket_width"]), float(cfg["ball_radius"]), float(cfg["racket_speed"])
    m = len(st["rackets"])
    k, rho = float(cfg["friction"]), float(cfg["air_resistance"])
    vx_max = float(max(abs(cfg["vx_range"][0]), abs(cfg["vx_range"][1]))) + k * v
    u_min = float(cfg["vy_range"][0])
    u_max = float(max(abs(cfg["vy_range"][0]), abs(cfg["vy_range"][1])))
    # 0. wind
    if windy(cfg):
        move_wind(cfg, st, key)
    before = list(st["rackets"])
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
        # 3. ball (§1.8: air resistance and wind first)
        if rho > 0 or windy(cfg):
            wx, wy = st["wind"]
            b["vx"] = clamp((1.0 - rho) * b["vx"] + wx, -vx_max, vx_max)
            vy = (1.0 - rho) * b["vy"] + wy
            mag = clamp(abs(vy), u_min, u_max)
            b["vy"] = mag if vy >= 0 else -mag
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
                if k > 0:
                    dists = [abs(b["x"] - c) for c in st["rackets"]]
                    j = dists.index(min(dists))
                    b["vx"] = clamp(b["vx"] + k * (st["rackets"][j] - before[j]), -vx_max, vx_max)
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
    st["wind"] = [float(x) for x in st.get("wind", [0.0, 0.0])]
    key = doc.get("noise", 0)
    for a in doc["actions"]:
        reward, term, trunc = step(cfg, st, a, key)
        out = dict(st)
        if not windy(cfg):
            del out["wind"]
        print(json.dumps({"state": out, "reward": reward, "terminated": term, "truncated": trunc}))
        if term or trunc:
            break


if __name__ == "__main__":
    main()

"""A CleanRL-style single-file DQN over the native vector env (``gymnasium.make_vec``): the
whole algorithm top to bottom, every hyperparameter one argument.

    python examples/python/cleanrl_dqn.py --total-timesteps 100000
"""

import argparse
import random
import time

import gymnasium as gym
import numpy as np
import torch
import torch.nn as nn

import pongsearch  # noqa: F401


def parse_args(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--env-id", default="pongsearch/Small-v0")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--num-envs", type=int, default=8, help="envs stepped together in Rust")
    p.add_argument("--total-timesteps", type=int, default=100_000, help="env steps, all envs together")
    p.add_argument("--learning-rate", type=float, default=1e-3)
    p.add_argument("--buffer-size", type=int, default=100_000)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--target-network-frequency", type=int, default=500, help="gradient steps between target syncs")
    p.add_argument("--batch-size", type=int, default=128)
    p.add_argument("--start-e", type=float, default=1.0)
    p.add_argument("--end-e", type=float, default=0.02)
    p.add_argument("--exploration-fraction", type=float, default=0.3)
    p.add_argument("--learning-starts", type=int, default=2_000)
    p.add_argument("--train-frequency", type=int, default=1, help="vector steps between gradient steps")
    return p.parse_args(argv)


class QNetwork(nn.Module):
    def __init__(self, envs):
        super().__init__()
        space = envs.single_observation_space
        self.register_buffer("lo", torch.tensor(space.low))
        self.register_buffer("span", torch.tensor(space.high - space.low))
        self.net = nn.Sequential(
            nn.Linear(space.shape[0], 64), nn.ReLU(), nn.Linear(64, 64), nn.ReLU(), nn.Linear(64, envs.single_action_space.n)
        )

    def forward(self, x):
        return self.net((x - self.lo) / self.span)


def linear_schedule(start_e, end_e, duration, t):
    return max(end_e, start_e + (end_e - start_e) * t / duration)


def main(argv=None):
    args = parse_args(argv)
    random.seed(args.seed)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    envs = gym.make_vec(args.env_id, num_envs=args.num_envs, autoreset_mode="SameStep")
    q_network = QNetwork(envs)
    optimizer = torch.optim.Adam(q_network.parameters(), lr=args.learning_rate)
    target_network = QNetwork(envs)
    target_network.load_state_dict(q_network.state_dict())

    d = envs.single_observation_space.shape[0]
    obs_buf = np.zeros((args.buffer_size, d), np.float32)
    next_buf = np.zeros((args.buffer_size, d), np.float32)
    act_buf = np.zeros(args.buffer_size, np.int64)
    rew_buf = np.zeros(args.buffer_size, np.float32)
    done_buf = np.zeros(args.buffer_size, np.float32)
    size, pos, grad_steps = 0, 0, 0

    obs, _ = envs.reset(seed=args.seed)
    obs = obs.copy()  # the vector env writes its arrays in place: keep our own
    start = time.time()
    returns = []
    for step in range(0, args.total_timesteps, args.num_envs):
        epsilon = linear_schedule(args.start_e, args.end_e, args.exploration_fraction * args.total_timesteps, step)
        if random.random() < epsilon:
            actions = np.random.randint(0, envs.single_action_space.n, size=args.num_envs)
        else:
            with torch.no_grad():
                actions = q_network(torch.from_numpy(obs)).argmax(dim=1).numpy()
        next_obs, rewards, terminations, truncations, infos = envs.step(actions)
        real_next = next_obs.copy()
        for e in np.flatnonzero(terminations | truncations):
            real_next[e] = infos["final_obs"][e]  # SAME_STEP: the ended episode's last state
            returns.append(int(infos["final_info"]["hits"][e]))  # the ended episode's hits
        idx = (pos + np.arange(args.num_envs)) % args.buffer_size
        obs_buf[idx], next_buf[idx], act_buf[idx] = obs, real_next, actions
        rew_buf[idx], done_buf[idx] = rewards / 100.0, terminations
        pos, size = (pos + args.num_envs) % args.buffer_size, min(size + args.num_envs, args.buffer_size)
        obs = next_obs.copy()

        if step > args.learning_starts and (step // args.num_envs) % args.train_frequency == 0:
            b = np.random.randint(0, size, args.batch_size)
            with torch.no_grad():
                target_max = target_network(torch.from_numpy(next_buf[b])).max(dim=1).values
                td_target = torch.from_numpy(rew_buf[b]) + args.gamma * target_max * (1 - torch.from_numpy(done_buf[b]))
            old_val = q_network(torch.from_numpy(obs_buf[b])).gather(1, torch.from_numpy(act_buf[b])[:, None]).squeeze(1)
            loss = nn.functional.mse_loss(td_target, old_val)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            grad_steps += 1
            if grad_steps % args.target_network_frequency == 0:
                target_network.load_state_dict(q_network.state_dict())
    last = returns[-100:]
    print(
        f"{args.total_timesteps} steps in {time.time() - start:.0f} s; "
        f"{len(returns)} training episodes, the last {len(last)} with {np.mean(last) if last else 0:.2f} mean hits"
    )
    return q_network


def mean_hits(q_network, seeds, env_id="pongsearch/Small-v0"):
    env = gym.make(env_id)
    hits = []
    for s in seeds:
        obs, _ = env.reset(seed=s)
        while True:
            with torch.no_grad():
                a = int(q_network(torch.from_numpy(obs)[None]).argmax())
            obs, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                hits.append(env.unwrapped.hits)
                break
    return float(np.mean(hits))


if __name__ == "__main__":
    q = main()
    print(f"CleanRL-style DQN: {mean_hits(q, range(10_000, 10_050)):.2f} mean hits on held-out seeds")

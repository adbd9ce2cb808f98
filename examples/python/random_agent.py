"""A random agent through Gymnasium: the smallest loop over a pongsearch env.

    python examples/python/random_agent.py
"""

import gymnasium as gym

import pongsearch  # noqa: F401  (registers the pongsearch/… ids)

env = gym.make("pongsearch/Small-v0")
hits = []
for episode in range(20):
    obs, info = env.reset(seed=episode)
    while True:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        if terminated or truncated:
            hits.append(env.unwrapped.hits)
            break
print(f"random agent: {sum(hits) / len(hits):.2f} mean hits over {len(hits)} episodes")

"""SB3's SAC on HalfCheetah-v5 at a short budget, to compare with our SAC expert run (a sanity check).

Run: .venv/bin/python benchmarks/sb3_halfcheetah_check.py  (prints env steps and mean eval return)
"""

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import SAC

torch.set_num_threads(1)

env = gym.make("HalfCheetah-v5")
m = SAC(
    "MlpPolicy",
    env,
    batch_size=256,
    learning_starts=1000,
    policy_kwargs={"net_arch": [256, 256]},
    seed=0,
    device="cpu",
)
for k in range(3):
    m.learn(7000 if k == 0 else 7000, reset_num_timesteps=False)
    ev = gym.make("HalfCheetah-v5")
    rets = []
    for s in range(3):
        o, _ = ev.reset(seed=100 + s)
        done = False
        R = 0
        while not done:
            a, _ = m.predict(o, deterministic=True)
            o, r, t, tr, _ = ev.step(a)
            R += r
            done = t or tr
        rets.append(R)
    print(m.num_timesteps, np.mean(rets), flush=True)

"""Forward and training-step time of the pixel value net in PyTorch on the CPU (one thread),
the same shapes as `cargo run --release -p pong-agents --example cnn_speed`."""

import time

import torch

torch.set_num_threads(1)
net = torch.nn.Sequential(
    torch.nn.Conv2d(4, 16, 8, stride=4), torch.nn.ReLU(),
    torch.nn.Conv2d(16, 32, 4, stride=2), torch.nn.ReLU(),
    torch.nn.Flatten(), torch.nn.Linear(1280, 64), torch.nn.ReLU(), torch.nn.Linear(64, 1),
)
opt = torch.optim.Adam(net.parameters(), lr=1e-3)
for batch in [1, 32, 256]:
    x = torch.rand(batch, 4, 46, 95)
    t_ = torch.full((batch, 1), 0.5)
    reps = max(2048 // batch, 8)
    with torch.no_grad():
        net(x)
        t = time.perf_counter()
        for _ in range(reps):
            net(x)
        fwd = (time.perf_counter() - t) / reps
    def step():
        opt.zero_grad()
        loss = ((net(x) - t_) ** 2).mean()
        loss.backward()
        opt.step()
    step()
    reps = max(512 // batch, 4)
    t = time.perf_counter()
    for _ in range(reps):
        step()
    stp = (time.perf_counter() - t) / reps
    print(f"batch {batch:>3}: forward {fwd * 1e6:>9.1f} us ({fwd * 1e6 / batch:.1f} us a state), train step {stp * 1e6:>9.1f} us")

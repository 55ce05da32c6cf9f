#!/usr/bin/python3
"""One discrete-SAC update (critic, policy, temperature, Polyak) of the IAHRL attention network
(or the H-CtRL MLP) in PyTorch, batch 128, timed: the reference for tools/bench/train.

    /usr/bin/python3 torch_update.py attention|mlp N [float64|float32]   -> the median ms of N updates
"""
import statistics
import sys
import time

import torch

torch.set_num_threads(1)
torch.manual_seed(0)

n, m, D, nq, dq, dv, hidden, B = 2, 5, 12, 6, 24, 24, 64, 128


def mlp(i, h, o):
    return torch.nn.Sequential(torch.nn.Linear(i, h), torch.nn.ReLU(), torch.nn.Linear(h, h), torch.nn.ReLU(),
                               torch.nn.Linear(h, o))


class Attention(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.wq, self.wk, self.wv = mlp(D, hidden, dq), mlp(D, hidden, dq), mlp(D, hidden, dv)
        self.eta = torch.nn.Parameter(torch.empty(nq - 1, D).uniform_(-1, 1))
        self.wa = torch.nn.Linear(n * nq * dv, n)

    def forward(self, ego, veh, mask):
        b = ego.shape[0]
        keep = torch.cat([torch.ones(b, 1, dtype=torch.bool), mask], dim=1)
        outs = []
        for i in range(n):
            e = ego[:, i:i + 1, :]
            q = self.wq(torch.cat([e, self.eta.expand(b, -1, -1)], dim=1))
            tokens = torch.cat([e, veh], dim=1)
            s = (q @ self.wk(tokens).transpose(1, 2)).masked_fill(~keep[:, None, :], float("-inf"))
            outs.append((torch.softmax(s, dim=-1) @ self.wv(tokens)).reshape(b, -1))
        return self.wa(torch.cat(outs, dim=1))


def main(kind, count, dtype):
    torch.set_default_dtype(getattr(torch, dtype))  # float64: as the C++ networks
    if kind == "attention":
        make = Attention
        x = (torch.randn(B, n, D), torch.randn(B, m, D), torch.rand(B, m) > 0.3)
        x2 = (torch.randn(B, n, D), torch.randn(B, m, D), torch.rand(B, m) > 0.3)
    else:
        make = lambda: mlp(26, hidden, n)  # noqa: E731
        x, x2 = (torch.randn(B, 26),), (torch.randn(B, 26),)
    pi, q = make(), make()
    qt = make()
    qt.load_state_dict(q.state_dict())
    log_alpha = torch.tensor(0.4).log().requires_grad_()
    opt_pi, opt_q = torch.optim.Adam(pi.parameters(), 3e-4), torch.optim.Adam(q.parameters(), 3e-4)
    opt_a = torch.optim.Adam([log_alpha], 3e-4)
    a = torch.randint(0, n, (B,))
    r, done = torch.randn(B), torch.zeros(B)
    target_entropy = 0.6 * torch.log(torch.tensor(float(n)))
    times = []
    for _ in range(count):
        t0 = time.perf_counter()
        alpha = log_alpha.exp().detach()
        with torch.no_grad():
            p2 = torch.softmax(pi(*x2), dim=1)
            v2 = (p2 * (qt(*x2) - alpha * torch.log(p2 + 1e-12))).sum(1)
            y = r + (1 - done) * 0.99 ** 30 * v2
        qs = q(*x)
        loss_q = ((qs.gather(1, a[:, None]).squeeze(1) - y) ** 2).mean()
        opt_q.zero_grad()
        loss_q.backward()
        opt_q.step()
        p = torch.softmax(pi(*x), dim=1)
        logp = torch.log(p + 1e-12)
        loss_pi = (p * (alpha * logp - qs.detach())).sum(1).mean()
        opt_pi.zero_grad()
        loss_pi.backward()
        opt_pi.step()
        entropy = -(p * logp).sum(1).mean().detach()
        loss_a = -(log_alpha * (target_entropy - entropy))
        opt_a.zero_grad()
        loss_a.backward()
        opt_a.step()
        with torch.no_grad():
            for pt, pc in zip(qt.parameters(), q.parameters()):
                pt.mul_(0.995).add_(0.005 * pc)
        times.append(1000 * (time.perf_counter() - t0))
    print("%.3f" % statistics.median(times[3:]))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3] if len(sys.argv) > 3 else "float64")

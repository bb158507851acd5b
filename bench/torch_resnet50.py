#!/usr/bin/env python3
"""PyTorch CPU baseline for bench_resnet50: torchvision ResNet-50, 2 threads."""
import time

import torch
import torchvision

torch.set_num_threads(2)
net = torchvision.models.resnet50().eval()
with torch.no_grad():
    for batch in (1, 3):
        x = torch.randn(batch, 3, 224, 224)
        net(x)
        times = []
        for _ in range(20 if batch == 1 else 8):
            t = time.perf_counter()
            net(x)
            times.append(time.perf_counter() - t)
        times.sort()
        best, median = times[0] * 1e3, times[len(times) // 2] * 1e3
        print(f"pytorch-cpu/resnet50/{batch}  {best:8.1f} ms  {best / batch:7.1f} ms/image  "
              f"{2 * 4.09e9 * batch / (best / 1e3) * 1e-9:6.1f} GFLOP/s (2 threads, best of {len(times)}; "
              f"median {median / batch:.1f} ms/image)")

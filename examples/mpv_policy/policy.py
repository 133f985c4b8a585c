"""The paper's two-branch policy (Fig. 3): a small ConvNet on the front view and one on the MPV, each
globally pooled into a feature vector, concatenated, then one linear layer to the 9 actions."""

from __future__ import annotations

import torch
from torch import nn

NUM_ACTIONS = 9


def branch(in_channels: int, width: int = 32) -> nn.Sequential:
    """Four strided 3x3 convolutions (the first 5x5), ReLU, then global max pooling to a `width`-vector:
    max pooling keeps "is there something close ahead" without keeping where."""
    return nn.Sequential(
        nn.Conv2d(in_channels, width // 2, 5, stride=2, padding=2),
        nn.ReLU(inplace=True),
        nn.Conv2d(width // 2, width, 3, stride=2, padding=1),
        nn.ReLU(inplace=True),
        nn.Conv2d(width, width, 3, stride=2, padding=1),
        nn.ReLU(inplace=True),
        nn.Conv2d(width, width, 3, stride=1, padding=1),
        nn.ReLU(inplace=True),
        nn.AdaptiveMaxPool2d(1),
        nn.Flatten(),
    )


class Policy(nn.Module):
    """Front branch, MPV branch or both (at least one), pooled features concatenated, linear to the
    9 action logits. forward(front, mpv): front (B, 3, H, W) uint8 (or None without the front branch),
    mpv (B, C, H', W') float (or None without the MPV branch)."""

    def __init__(self, use_front: bool, use_mpv: bool, mpv_channels: int = 3, width: int = 32) -> None:
        super().__init__()
        if not (use_front or use_mpv):
            raise ValueError("use_front, use_mpv: the policy needs at least one branch")
        self.front = branch(3, width) if use_front else None
        self.mpv = branch(mpv_channels, width) if use_mpv else None
        self.head = nn.Linear(width * (int(use_front) + int(use_mpv)), NUM_ACTIONS)

    def forward(self, front: torch.Tensor | None, mpv: torch.Tensor | None) -> torch.Tensor:
        """The action logits (B, 9)."""
        features = []
        if self.front is not None:
            assert front is not None
            features.append(self.front(front.float() / 127.5 - 1.0))
        if self.mpv is not None:
            assert mpv is not None
            features.append(self.mpv(mpv.float()))
        return self.head(torch.cat(features, 1))

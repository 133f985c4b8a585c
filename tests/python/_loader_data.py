"""Helpers for the planview.torch loader and collate tests that DataLoader workers started with spawn
must import by name (keep this module light: it is imported by every spawned worker)."""

from __future__ import annotations

from typing import Any


class SharedMemoryProbe:
    """A collate_fn wrapping another one: records, where the batch was collated (in the worker), whether
    its "plan_view" tensor was already in shared memory before the DataLoader sent it on."""

    def __init__(self, collate_fn: Any) -> None:
        self.collate_fn = collate_fn

    def __call__(self, samples: list) -> dict:
        batch = self.collate_fn(samples)
        batch["shared_in_worker"] = batch["plan_view"].is_shared()
        return batch

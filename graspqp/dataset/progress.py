"""The progress bar of a dataset run: objects, trials, grasps per second and ETA (tqdm)."""

from __future__ import annotations

from typing import Any, TextIO


class RunProgress:
    """A tqdm bar counting trials (``grasp/s`` is its rate), objects in its description.

    Disabled (silent) unless ``enabled``; the caller enables it on a terminal only.
    Objects and trials done by an earlier run (``--resume``) start the bar.
    """

    def __init__(self, objects: int, trials: int, objects_done: int, trials_done: int, enabled: bool,
                 stream: TextIO) -> None:
        self.objects = objects
        self.objects_done = objects_done
        self.bar: Any = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=trials, initial=trials_done, unit="grasp", file=stream, dynamic_ncols=True,
                            desc=self._description(), smoothing=0.05)

    def _description(self) -> str:
        return f"objects {self.objects_done}/{self.objects}"

    def advance(self, trials: int, objects: int) -> None:
        self.objects_done += objects
        if self.bar is not None:
            self.bar.set_description_str(self._description(), refresh=False)
            self.bar.update(trials)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()

"""A recording stand-in for ``meshcat.Visualizer`` shared by the viewer tests."""

from __future__ import annotations

import numpy as np

__all__ = ["URL", "RecordingViewer", "keyframes"]

URL = "http://127.0.0.1:7000/static/"


class RecordingViewer:
    """Records what a ``meshcat.Visualizer`` would be sent, by absolute path."""

    def __init__(self, log: dict | None = None, path: tuple[str, ...] = ()) -> None:
        self.log = log if log is not None else {"objects": {}, "transforms": {},
                                                "properties": {}, "sent": [],
                                                "animations": []}
        self.path = path

    def __getitem__(self, key: str) -> RecordingViewer:
        parts = tuple(p for p in key.split("/") if p)
        return RecordingViewer(self.log, parts if key.startswith("/") else self.path + parts)

    @property
    def key(self) -> str:
        return "/".join(self.path)

    @property
    def window(self) -> RecordingViewer:
        return self

    def send(self, command) -> None:  # noqa: ANN001 - DAE meshes go straight to the window
        self.log["sent"].append(command)

    def set_object(self, obj, material=None) -> None:  # noqa: ANN001
        self.log["objects"][self.key] = (obj, material)

    def set_transform(self, T=None) -> None:  # noqa: ANN001
        self.log["transforms"][self.key] = np.eye(4) if T is None else np.asarray(T, float)

    def set_property(self, name: str, value) -> None:  # noqa: ANN001
        self.log["properties"][(self.key, name)] = value

    def set_animation(self, animation, play: bool = True, repetitions: int = 1) -> None:  # noqa: ANN001
        self.log["animations"].append(animation)

    def delete(self) -> None:
        pass

    def get_image(self) -> None:
        return None

    def url(self) -> str:
        return URL


def keyframes(log: dict) -> dict[str, dict[str, list]]:
    """``path -> property -> [(frame, value), ...]`` of the last animation sent (paths
    without the leading ``meshcat/``)."""
    anim = log["animations"][-1]
    out: dict[str, dict[str, list]] = {}
    for path, clip in anim.clips.items():
        key = "/".join(path.entries[1:])
        out[key] = {name: list(zip(t.frames, t.values, strict=True))
                    for name, t in clip.tracks.items()}
    return out

"""Action gist charts (Fig. 3.2, 5.6): a row per finger, a bar per meta motion with its number.

Closing motions (5-8) are drawn in warm colours, opening motions (1-4) in cool colours, idle
(9) in grey; segment boundaries are drawn as vertical lines over the chart. Matplotlib is
imported inside the functions, so ``gist`` works without it; the functions return a Figure
and never show or save it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from gist.action import FINGERS, IDLE, ActionGist
from gist.optional import require_matplotlib

# Cool (blue) series for opening 1-4, warm (red) series for closing 5-8, grey for idle.
LABEL_COLOURS: dict[int, str] = {
    1: "#9ecae1",
    2: "#6baed6",
    3: "#3182bd",
    4: "#08519c",
    5: "#fcae91",
    6: "#fb6a4a",
    7: "#de2d26",
    8: "#a50f15",
    IDLE: "#d9d9d9",
}


def action_gist_chart(
    gist: ActionGist,
    boundaries: Sequence[int] = (),
    title: str = "",
    min_label_frames: int = 3,
) -> Any:
    """The action gist chart of Fig. 3.2 / 5.6, with optional segment lines (frames).

    Args:
        gist: the action gist.
        boundaries: segment start frames to draw as vertical lines (Fig. 5.6).
        title: figure title.
        min_label_frames: bars shorter than this get no number (it would not fit).

    Raises:
        BackendNotAvailableError: matplotlib is not installed.
    """
    plt = require_matplotlib()
    fingers = [f for f in FINGERS if f in gist.motions]
    fig, ax = plt.subplots(figsize=(10, 0.6 * len(fingers) + 1.2))
    for row, finger in enumerate(fingers):
        y = len(fingers) - 1 - row
        for m in gist.motions[finger]:
            ax.barh(
                y, m.length, left=m.start, height=0.8, color=LABEL_COLOURS[m.label], edgecolor="white", linewidth=0.3
            )
            if m.length >= min_label_frames:
                ax.text(m.start + m.length / 2, y, str(m.label), ha="center", va="center", fontsize=7)
    for b in boundaries:
        ax.axvline(b, color="#f0c000", linewidth=1.5)
    ax.set_yticks(range(len(fingers)))
    ax.set_yticklabels(list(reversed(fingers)))
    ax.set_xlim(0, gist.n_frames)
    ax.set_xlabel("glove frame")
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return fig

"""The state-action gist chart of Appendix A (Fig. A.1, A.3, A.5): motions and criteria together.

One row per finger: its meta motions as numbered bars in the action gist colours
(:data:`gist.charts.LABEL_COLOURS`: warm closing, cool opening, grey idle), and under them a strip
with the finger's contact criterion per stage (black: touching, white: not touching, half: going
to touch or to leave). Stage boundaries, the checking moments, are vertical lines; the other
criteria of each stage (position, rotation, ...) are written under the chart at the stage, so the
chart reads as Fig. A.1 explains: "we read the criteria information at the boundary of two
adjacent motions". Matplotlib comes with the ``viz`` extra; the function returns the Figure.
"""

from __future__ import annotations

from typing import Any

from gist.action import FINGERS
from gist.charts import LABEL_COLOURS
from gist.optional import require_matplotlib
from gist.state import Contact, ContactChange, ContactForce, StateActionGist

_FINGER_KINDS = (Contact, ContactChange, ContactForce)


def state_action_gist_chart(gist: StateActionGist, title: str = "") -> Any:
    """Draw a state-action gist over normalised time (the trial's, or the demonstration's).

    Args:
        gist: the script; its action gist, if it carries one, gives the motion bars.
        title: figure title (default the script's name).

    Raises:
        BackendNotAvailableError: matplotlib is not installed.
    """
    plt = require_matplotlib()
    action = gist.action_gist()
    fingers = [f for f in FINGERS if action is None or f in action.motions]
    fig, ax = plt.subplots(figsize=(12, 1.0 + 0.75 * len(fingers) + 0.25 * _text_rows(gist)))
    ends = [0.0, *gist.ends.tolist()]
    for row, finger in enumerate(fingers):
        y = len(fingers) - 1 - row
        if action is not None:
            n = action.n_frames
            for m in action.motions[finger]:
                ax.barh(
                    y + 0.15,
                    m.length / n,
                    left=m.start / n,
                    height=0.55,
                    color=LABEL_COLOURS[m.label],
                    edgecolor="white",
                    linewidth=0.3,
                )
                if m.length / n > 0.012:
                    ax.text(
                        (m.start + m.length / 2) / n,
                        y + 0.15,
                        str(m.label),
                        ha="center",
                        va="center",
                        fontsize=7,
                    )
        for k, stage in enumerate(gist.stages):
            for c in stage.criteria:
                if isinstance(c, _FINGER_KINDS) and c.finger == finger:
                    _contact_cell(ax, ends[k], ends[k + 1], y - 0.3, c)
    ax.set_yticks(range(len(fingers)), fingers[::-1])
    for e in gist.ends:
        ax.axvline(e, color="k", lw=0.6, ls=":")
    for k, stage in enumerate(gist.stages):
        others = [c.describe() for c in stage.criteria if not isinstance(c, _FINGER_KINDS)]
        for i, text in enumerate(others):
            ax.text(
                (ends[k] + ends[k + 1]) / 2,
                -0.75 - 0.3 * i,
                text,
                ha="center",
                va="top",
                fontsize=6,
                rotation=0,
            )
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.8 - 0.3 * _text_rows(gist), len(fingers) - 0.4)
    ax.set_xlabel("normalised time (stage boundaries dotted; strips: contact criteria, black = touching)")
    ax.set_title(title or gist.name)
    fig.tight_layout()
    return fig


def _text_rows(gist: StateActionGist) -> int:
    return max((sum(not isinstance(c, _FINGER_KINDS) for c in s.criteria) for s in gist.stages), default=0)


def _contact_cell(ax: Any, start: float, stop: float, y: float, c: Contact | ContactChange | ContactForce) -> None:
    height = 0.18
    if isinstance(c, ContactChange):
        # half filled: the second half for "touches", the first for "leaves"
        ax.barh(y, stop - start, left=start, height=height, color="white", edgecolor="k", linewidth=0.4)
        mid = (start + stop) / 2
        left = mid if c.to == "touch" else start
        ax.barh(y, (stop - start) / 2, left=left, height=height, color="k")
    else:
        touching = c.touching if isinstance(c, Contact) else c.lower > 0
        ax.barh(
            y,
            stop - start,
            left=start,
            height=height,
            color="k" if touching else "white",
            edgecolor="k",
            linewidth=0.4,
        )

"""The paper's Figure 2: estimation errors e(t) = x - xhat(t) of the observer-based design.

Sensors {6, 7, 8} (output feedback is infeasible there, Corollary 2), observer poles
-1, ..., -11, x(0) = [1, 2, ..., 11], observer started at zero. Also draws what the adversary
sees: the compromised outputs of two initial states a multiple of vhat apart, with and without
the controller.

    python examples/figure2.py [OUT_DIR]      # writes figure2.png and adversary.png
"""

from __future__ import annotations

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # headless: files only
import matplotlib.pyplot as plt  # noqa: E402

import obsblock  # noqa: E402


def main(out: pathlib.Path) -> list:
    out.mkdir(parents=True, exist_ok=True)
    s = obsblock.simulate("paper-observer", approach="observer", x0="ramp", t_end=10.0, dt=0.01)
    t, errors = s["t"], s["estimation_errors"][0]

    fig, ax = plt.subplots(figsize=(7, 4))
    for node, e in enumerate(errors, start=1):
        ax.plot(t, e, label=f"$e_{{{node}}}$")
    ax.set_xlabel("t")
    ax.set_ylabel(r"$e(t) = x - \hat{x}(t)$")
    ax.set_title("Observer-based design, sensors {6, 7, 8} (Figure 2)")
    ax.legend(ncol=4, fontsize=7)
    fig.tight_layout()
    figure2 = out / "figure2.png"
    fig.savefig(figure2, dpi=120)
    plt.close(fig)

    check = s["adversary"]
    fig, (closed, opened) = plt.subplots(1, 2, figsize=(9, 3.5), sharey=True)
    nodes = s["design"]["compromised"]
    for ax, runs, title in [(closed, check["closed_loop_outputs"], "with the controller"),
                            (opened, check["open_loop_outputs"], "without")]:
        for i, node in enumerate(nodes):
            line, = ax.plot(t, runs[0][i], label=f"node {node}")
            ax.plot(t, runs[1][i], "--", color=line.get_color())
        ax.set_title(f"compromised outputs, {title}")
        ax.set_xlabel("t")
    closed.legend(fontsize=7)
    fig.suptitle(f"two initial states {check['shift']:.3g} vhat apart: solid and dashed "
                 f"(closed loop differ by {check['max_output_difference']:.1e})", fontsize=9)
    fig.tight_layout()
    adversary = out / "adversary.png"
    fig.savefig(adversary, dpi=120)
    plt.close(fig)
    print(f"observer converged (1e-3 of its initial error) from t = {s['convergence_time']:.2f}")
    print(f"wrote {figure2} and {adversary}")
    return [figure2, adversary]


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "."))

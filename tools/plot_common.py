"""What the plot scripts share: reading a result CSV into columns, saving a figure."""
import csv
import io
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    """Columns of a CSV with a header row, as lists of floats ({} when empty)."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]} if rows else {}


# The exit status that tells terron a figure could not be written (a full
# disk): unlike a missing matplotlib, that stops the run unpublished.
WRITE_FAILED = 75


def save(fig, folder, name, tight=True):
    """The figure as name in folder, whole or not at all (written beside it, then renamed).
    tight=False keeps a layout the caller made (tight_layout ignores figure legends)."""
    if tight:
        fig.tight_layout()
    image = io.BytesIO()
    fig.savefig(image, format="png", dpi=110)
    plt.close(fig)
    path = os.path.join(folder, name)
    tmp = path + ".tmp"
    try:
        with open(tmp, "wb") as f:
            f.write(image.getvalue())
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        if os.path.exists(tmp):
            os.remove(tmp)
        sys.stderr.write(f"{path}: cannot write the figure ({e.strerror})\n")
        sys.exit(WRITE_FAILED)

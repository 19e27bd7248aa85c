"""``--labels``: the coarse mesh's vertex keys (and half-edges) written on its drawings."""

import matplotlib

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from topofind.cli import main  # noqa: E402
from topofind.engine.examples import topology_0  # noqa: E402
from topofind.errors import InputError  # noqa: E402
from topofind.geometry.draw import label_coarse  # noqa: E402


def texts(labels):
    fig, ax = plt.subplots()
    label_coarse(ax, topology_0(), labels)
    out = [t.get_text() for t in ax.texts]
    plt.close(fig)
    return out


def test_vertex_keys_and_half_edges_are_written():
    mesh = topology_0()
    assert sorted(texts("vertices"), key=int) == [str(v) for v in range(20)]
    sides = {f"{u},{v}" for f, c in mesh.face.items() for u, v in zip(c, c[1:] + c[:1])}
    both = texts("halfedges")
    assert set(both) - {str(v) for v in range(20)} == sides and len(sides) == 48
    assert texts(None) == []
    with pytest.raises(InputError, match="--labels"):
        texts("faces")


def test_the_commands_draw_with_labels(tmp_path, capsys):
    from topofind.formats import write_mesh

    write_mesh(topology_0(), tmp_path / "t0.json")
    assert main(["info", str(tmp_path / "t0.json"), "--draw", str(tmp_path / "i.png"), "--labels", "halfedges"]) == 0
    assert (tmp_path / "i.png").stat().st_size > 10_000
    assert main(["densify", str(tmp_path / "t0.json"), "--density", "2", "-o", str(tmp_path / "d.json"),
                 "--draw", str(tmp_path / "d.png"), "--labels"]) == 0
    assert (tmp_path / "d.png").exists()
    assert main(["info", str(tmp_path / "t0.json"), "--draw", str(tmp_path / "i.pdf")]) == 2
    assert not (tmp_path / "i.pdf").exists()
    capsys.readouterr()

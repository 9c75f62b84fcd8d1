import matplotlib
import pytest

from iptm.forecast.preview import PreviewBuilder, smoothed_forecast
from iptm.report.trajectory_figures import preview_figure
from iptm.sim.cycles import load_cycle


def test_preview_figure_draws_short_long_and_stages(vehicle, tmp_path):
    tr = load_cycle("udds").iloc[:301].reset_index(drop=True)
    pb = PreviewBuilder(vehicle, tr, 5, 10, 680.0, "estimated", forecast=smoothed_forecast(tr, 30))
    fig = preview_figure(pb, tr, 60.0)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("short-range" in s for s in labels) and any("stage means" in s for s in labels)
    assert ax.get_xlabel() == "trip time (s)"
    fig.savefig(tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 5000
    with pytest.raises(ValueError, match="t_s=400"):
        preview_figure(pb, tr, 400.0)
    matplotlib.pyplot.close("all")

"""The plots as a person reads them: panels by partition and unit, a readable
number per page, distinct colours, named axes, nothing drawn over anything
else. Structure read from the figures, not pixels."""

from __future__ import annotations

import warnings
from itertools import combinations
from collections.abc import Iterator
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox

from ecu_stub.cli import main
from ecu_stub.plots.engine import engine_figures
from ecu_stub.plots.series import (CURVES_PER_PANEL, NAMED_CURVES, PANELS_PER_PAGE, SCALE_SPAN, Series, page_figure,
                               pages, timing_figure, trace_series)
from ecu_stub.common.run_folder import Trace, load_report, load_trace, split_column


@pytest.fixture(autouse=True)
def close_figures() -> Iterator[None]:
    yield
    plt.close("all")


def figures(series: list[Series]) -> list[Figure]:
    """Every page, as `ecu-stub plot` draws them."""
    all_pages = pages(series)
    return [page_figure(page, n, len(all_pages)) for n, page in enumerate(all_pages, start=1)]


def layout_problems(fig: Figure) -> list[str]:
    """Text or legends drawn over each other, tick labels closer than a few
    pixels (they read as one), and legends drawn over curves."""
    fig.canvas.draw()
    problems = []
    legends = [(f"legend of axes {i}", ax.get_legend().get_window_extent())
               for i, ax in enumerate(fig.axes) if ax.get_legend() is not None]
    texts: list[tuple[str, Bbox]] = []
    for i, ax in enumerate(fig.axes):
        frame = ax.get_window_extent()
        for axis, lo, hi in ((ax.xaxis, frame.x0, frame.x1), (ax.yaxis, frame.y0, frame.y1)):
            ticks = []
            for label in axis.get_ticklabels(which="both"):
                box = label.get_window_extent()
                centre = (box.x0 + box.x1) / 2 if axis is ax.xaxis else (box.y0 + box.y1) / 2
                if label.get_visible() and label.get_text() and lo - 1 <= centre <= hi + 1:  # drawn ticks only
                    ticks.append((f"axes {i} tick label {label.get_text()!r}", box))
            problems += [f"{a} runs into {b}" for (a, x), (b, y) in combinations(ticks, 2)
                         if x.padded(2).overlaps(y.padded(2))]
            texts += ticks
        for what in (ax.xaxis.label, ax.yaxis.label, ax.title):
            if what.get_text():
                texts.append((f"axes {i} label {what.get_text()!r}", what.get_window_extent()))
        for line in ax.get_lines():
            xy = line.get_transform().transform(line.get_xydata())
            for name, box in legends:
                inside = ((xy[:, 0] > box.x0) & (xy[:, 0] < box.x1) & (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1))
                if inside.any():
                    problems.append(f"{name} is drawn over the curve {line.get_label()!r} of axes {i}")
    problems += [f"{a} overlaps {b}" for (a, x), (b, y) in combinations(legends, 2) if x.overlaps(y)]
    problems += [f"{a} overlaps {b}" for a, x in legends for b, y in texts if x.overlaps(y)]
    return problems


def check_pages(pages: list[Figure], columns: list[str]) -> None:
    """Every column once, panels of one partition, unit and scale, distinct
    colours, named axes, a readable page."""
    plotted = []
    for fig in pages:
        assert 1 <= len(fig.axes) <= PANELS_PER_PAGE
        for ax in fig.axes:
            labels = [line.get_label() for line in ax.get_lines()]
            plotted += labels
            units = {split_column(next(c for c in columns if c.startswith(label + " [")))[1] for label in labels}
            assert len(units) == 1, labels
            assert len({label.split("/")[0] for label in labels}) == 1, labels
            assert len(labels) <= CURVES_PER_PANEL, labels
            colours = [line.get_color() for line in ax.get_lines()]
            assert len(set(colours)) == len(colours), (labels, colours)
            ylabel = ax.get_ylabel().replace("\n", " ")
            assert "[1]" not in ylabel
            if units == {"1"}:  # dimensionless: the axis says what it shows
                assert len(labels) <= NAMED_CURVES and ylabel.endswith("[-]"), ylabel
                assert all(label.rsplit(".", 1)[-1] in ylabel for label in labels), (ylabel, labels)
            magnitudes = [np.abs(line.get_ydata()).max() for line in ax.get_lines()]
            nonzero = [m for m in magnitudes if m > 0]
            assert not nonzero or max(nonzero) <= SCALE_SPAN * min(nonzero), (labels, magnitudes)
        assert layout_problems(fig) == []
    assert sorted(plotted) == sorted(split_column(c)[0] for c in columns)


def test_an_engine_run_is_split_into_readable_pages(engine_run: Path) -> None:
    trace = load_trace(engine_run)
    assert len(trace.columns) > 100
    pages = figures(trace_series(trace))
    assert len(pages) > 1
    check_pages(pages, trace.columns)


def test_the_pages_are_written_without_layout_warnings(engine_run: Path, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # tight_layout's "cannot make Axes height small enough" among them
        assert main(["plot", str(engine_run), "-o", str(tmp_path / "out.png")]) == 0
    pages = sorted(tmp_path.glob("out-*.png"), key=lambda p: int(p.stem.split("-")[1]))
    assert len(pages) > 1 and [p.stem for p in pages] == [f"out-{n}" for n in range(1, len(pages) + 1)]
    assert not (tmp_path / "out.png").exists()
    assert f"the outputs take {len(pages)} pages" in capsys.readouterr().out


def test_chosen_columns_make_one_page(engine_run: Path) -> None:
    trace = load_trace(engine_run)
    chosen = ["airpath/sensors.lambda", "airpath/sensors.map", "cyl1/cyl1.p", "airpath/sensors.afr"]
    pages = figures(trace_series(trace, chosen))
    assert len(pages) == 1
    check_pages(pages, [c for c in trace.columns if split_column(c)[0] in chosen])
    ylabels = sorted(ax.get_ylabel() for ax in pages[0].axes)
    # lambda (~1) and the air-fuel ratio (~15) are both dimensionless but apart in scale
    assert ylabels == ["afr [-]", "lambda [-]", "map [Pa]", "p [Pa]"]


def test_a_panel_holds_one_scale_and_few_curves() -> None:
    t = np.linspace(0.0, 1.0, 11)
    series = [Series(f"p/c.x{i}", "Pa", t, np.full(11, 1e5 * (1 + i / 100))) for i in range(9)]
    series.append(Series("p/c.small", "Pa", t, np.full(11, 10.0)))
    pages = figures(series)
    panels = [[line.get_label() for line in ax.get_lines()] for ax in pages[0].axes]
    assert panels == [["p/c.small"], [f"p/c.x{i}" for i in range(4)], [f"p/c.x{i}" for i in range(4, 9)]]


def with_speed(trace: Trace, speed_rpm: np.ndarray) -> Trace:
    values = trace.values.copy()
    values[:, trace.index("airpath/sensors.engine_speed")] = speed_rpm
    return Trace(trace.time_s, trace.columns, values)


def test_engine_figures_title_the_speed_of_the_plotted_cycles(engine_run: Path) -> None:
    """A dynamometer point that started elsewhere (crankshaft.speed0_rpm): the
    run's mean would say 2300 rpm where the plotted cycles ran at 2500."""
    trace = load_trace(engine_run)
    t = trace.time_s
    trace = with_speed(trace, np.where(t < 0.05, 2000.0 + 1e4 * t, 2500.0))
    figs = engine_figures(trace)
    assert "2500 rpm, MAP" in figs["engine_pressure.png"].axes[0].get_title()
    assert "means over the cycle" in figs["engine_pv.png"].axes[0].get_title()
    assert "2500 rpm, MAP" in figs["engine_map_torque.png"].axes[0].get_title()
    assert "bar (means over them)" in figs["engine_map_torque.png"].axes[0].get_title()


def test_engine_figures_are_readable(engine_run: Path) -> None:
    figs = engine_figures(load_trace(engine_run))
    for name, fig in figs.items():
        assert layout_problems(fig) == [], name
        for ax in fig.axes:
            colours = [line.get_color() for line in ax.get_lines()]
            assert len(set(colours)) == len(colours), name
    pv = figs["engine_pv.png"].axes[0]
    pv.figure.canvas.draw()
    # plain numbers on both log axes, a few per decade
    volumes = [label.get_text() for label in pv.xaxis.get_ticklabels() if label.get_text()]
    assert {"0.1", "0.2"} <= set(volumes) and all("10^" not in v and "times" not in v for v in volumes), volumes


def test_the_timing_figure_shows_deadlines_only_in_real_time(two_lags_run: Path, two_lags_realtime_run: Path) -> None:
    for run, realtime in ((two_lags_run, False), (two_lags_realtime_run, True)):
        fig = timing_figure(load_report(run), run / "step_timing.csv")
        assert layout_problems(fig) == [], run
        for ax in fig.axes[:-1]:  # the histograms, one per worker
            shown = ax.get_legend_handles_labels()[1]
            assert shown == (["wake latency", "execution", "turnaround", "period"] if realtime else ["execution"])
            assert ("overruns" in ax.get_title()) == realtime
            assert ("no deadlines" in ax.get_title()) != realtime


def test_an_unknown_column_offers_the_nearest_names_not_every_column(engine_run: Path, tmp_path: Path,
                                                                     capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plot", str(engine_run), "-c", "airpath/sensors.lamda", "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert "no column 'airpath/sensors.lamda' in outputs.csv; did you mean 'airpath/sensors.lambda'" in err, err
    assert len(err) < 300 and err.count("/") < 8, err  # a few names, not the run's hundreds of columns

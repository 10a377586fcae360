"""Report figures drawn from metrics alone."""

from pipeline.report import draw_baseline_sweep


def _station(sid, baseline, rms):
    bins = [
        {"z_m": z, "count": 100, "rms_error_m": rms * z**2, "median_abs_error_m": rms * z**2}
        for z in (2.5, 5.5, 9.5)
    ]
    return {"id": sid, "status": "ok", "baseline_gt_m": baseline, "colony": {"bins": bins}}


def test_the_baseline_sweep_is_drawn_only_for_two_or_more_baselines(tmp_path):
    dense = {
        "sigma_d_px_median": 0.2,
        "focal_median_px": 554.0,
        "stations": [_station("a", 0.5, 0.004), _station("b", 2.0, 0.001)],
    }
    assert draw_baseline_sweep(dense, tmp_path / "sweep.png")
    assert (tmp_path / "sweep.png").stat().st_size > 1000
    dense["stations"] = dense["stations"][:1]
    assert not draw_baseline_sweep(dense, tmp_path / "none.png")
    assert not (tmp_path / "none.png").exists()

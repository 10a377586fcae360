"""Report figures drawn from metrics alone."""

from pipeline.report import draw_baseline_sweep


def _baseline(baseline, rms):
    bins = [{"z_m": z, "count": 100, "rms_error_m": rms * z**2} for z in (2.5, 5.5, 9.5)]
    return {"baseline_m": baseline, "bins": bins}


def test_the_baseline_sweep_is_drawn_only_for_two_or_more_baselines(tmp_path):
    dense = {
        "reference_sigma_d_px": 0.25,
        "focal_median_px": 554.0,
        "baselines": [_baseline(0.5, 0.004), _baseline(2.0, 0.001)],
    }
    assert draw_baseline_sweep(dense, tmp_path / "sweep.png")
    assert (tmp_path / "sweep.png").stat().st_size > 1000
    dense["baselines"] = dense["baselines"][:1]
    assert not draw_baseline_sweep(dense, tmp_path / "none.png")
    assert not (tmp_path / "none.png").exists()


def test_the_scorecard_marks_each_target_met_or_missed():
    from pipeline import config as config_mod
    from pipeline.evaluate.summary import mission_wall_clock, runtime_row, scorecard

    targets = config_mod.from_dict({"run": "t"}).targets

    metrics = {
        "render": {"backprojection_within_tolerance_min": 0.999},
        "plan": {"num_tasks_done": 20, "num_tasks_appeared": 21},
        "calibrate": {
            "num_ok": 2,
            "num_stations": 3,
            "rotation_error_deg_median": 0.02,
            "direction_error_deg_median": 0.7,
            "scale_error_pct_median": None,  # nothing calibrated: no verdict
            "fallback_stations": ["s01"],
            "stations": [
                {"id": "s00", "methods": {"colony": {"status": "ok", "rotation_error_deg": 0.01}}},
                {"id": "s01", "methods": {"colony": {"status": "ok", "rotation_error_deg": 0.03}}},
                {
                    "id": "s02",
                    "methods": {
                        "colony": {"status": "failed", "reason": "too few inliers (7 < 30)"}
                    },
                },
            ],
        },
        "sparse": {"within_5pct": 0.9},
        "dense": {
            "completeness": 0.86,
            "rms_over_theory_trimmed_max": 2.5,
            "rms_over_theory_trimmed_median": 1.1,
            "rms_over_theory_max": 40.0,
            "floor_within_5pct_median": 0.99,
            "reference_sigma_d_px": 0.25,
            "min_bin_pixels": 500,
            "trim_share": 0.02,
        },
        "integrate": {"status": "ok", "ate_ratio": 0.15, "map_f1_10cm": 0.7},
        "floorplan": {
            "wall_f1_10cm": 0.9,
            "room_mean_iou": 0.5,
            "rooms": {
                "num_gt": 2,
                "rooms": [{"gt_room": "room0", "iou": 0.95}, {"gt_room": "corridor", "iou": 0.05}],
            },
        },
        "measure": {
            "status": "ok",
            "found_share": 0.65,
            "found_share_by_kind": {"box": 0.8, "desk": 0.0},
            "unmatched_objects": 3,
            "size_error_median_m": 0.025,
            "size_error_median_by_axis_m": [0.03, 0.02, 0.02],
        },
        "view": {
            "status": "ok",
            "covered_share_in_spaces_median": 0.95,
            "psnr_median": 22.9,
            "ssim_median": 0.64,
            "depth_error_median_m": 0.025,
            "views": [
                {"id": "v00", "covered_share": 0.9, "psnr_db": 20.0, "ssim": 0.6},
                {"id": "v01", "covered_share": 1.0, "psnr_db": 25.8, "ssim": 0.7},
            ],
        },
    }
    for v in metrics["view"]["views"]:
        v["depth_error_median_m"] = 0.025
    rows = scorecard(metrics, targets)
    verdicts = [(r["stage"], r["ok"]) for r in rows]
    assert verdicts == [
        ("render", True),
        ("plan", False),
        ("calibrate", False),  # stations calibrated: 2 of 3
        ("calibrate", True),  # rotation
        ("calibrate", False),  # direction
        ("calibrate", None),  # scale
        ("sparse", None),  # no target
        ("dense", True),  # completeness
        ("dense", False),  # worst bin's RMS against theory
        ("dense", True),  # the bins' median
        ("dense", None),  # untrimmed: no target
        ("dense", None),  # the floor: no target
        ("integrate", True),  # ATE ratio
        ("integrate", False),  # map F1
        ("floorplan", True),
        ("floorplan", False),  # rooms found: 1 of 2
        ("floorplan", False),  # mean room IoU
        ("measure", False),  # furniture found
        ("measure", True),  # their size error
        ("view", True),  # covered
        ("view", False),  # PSNR
        ("view", False),  # SSIM
        ("view", False),  # depth error
    ]
    # a missed target says why, from the same metrics
    why = {r["key"]: r["why"] for r in rows}
    assert why["calibrated"] == (
        "1 of 3 failed: too few inliers (s02); 1 by the fallback descriptor (s01)"
    )
    assert why["rotation_deg"] == "worst of 2 calibrated: s01 0.030, s00 0.010"
    assert why["rooms_found"] == "not found (IoU): corridor 0.05"
    assert why["tasks"] == "1 of 21 tasks not done"
    assert why["furniture_found"] == "found by kind: box 0.80, desk 0.00; 3 objects match no piece"
    assert why["view_psnr"] == "worst views: v00 20.0, v01 25.8"
    jobs = [{"seconds": 30.0, "end": 100.0}, {"seconds": 50.0, "end": 200.0}]
    assert mission_wall_clock(jobs) == 130.0 and mission_wall_clock([]) is None  # 70 -> 200
    assert runtime_row(130.0, targets)["ok"] and not runtime_row(601.0, targets)["ok"]
    jobs = [{"job": "render/s00", "seconds": 30.0}, {"job": "render/s01", "seconds": 50.0}]
    jobs.append({"job": "plan", "seconds": 5.0})
    assert runtime_row(601.0, targets, jobs)["why"] == "job time by rule: render 80, plan 5 s"
    # a mission's own targets: the same numbers judged by looser ones
    loose = config_mod.from_dict(
        {"run": "t", "targets": {"calibrate_direction_deg": 1.0, "integrate_map_f1": 0.6}}
    ).targets
    verdicts = dict(((r["stage"], r["quantity"]), r["ok"]) for r in scorecard(metrics, loose))
    assert verdicts[("calibrate", "median translation direction error (deg)")] is True
    assert verdicts[("integrate", "global map F1 at 10 cm")] is True
    # null: not judged (the tiny missions' rooms)
    unjudged = config_mod.from_dict(
        {"run": "t", "targets": {"floorplan_rooms_found": None, "floorplan_room_iou": None}}
    ).targets
    rooms = [r for r in scorecard(metrics, unjudged) if r["key"] in ("rooms_found", "room_iou")]
    assert [(r["value"], r["target"], r["ok"]) for r in rooms] == [
        (0.5, "–", None),
        (0.5, "–", None),
    ]

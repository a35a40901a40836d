#!/usr/bin/env python3
"""One report from a scripts/device-check folder: report.json and report.md (docs/gpu.md).

Reads DIR/machine.txt, devices.txt, steps.tsv, selftest-*/selftest.json and
bench/{table1,latency,ceiling}.json as written by device-check; standard library only, since the
GPU machine's Python is whatever its image has. Usage: report.py DIR
"""
import json
import os
import sys

MODES = ["GI", "GI+L", "GI+O", "GI+L+O", "LOCAL", "RDRS10"]


def read_text(path):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return f.read()
    except OSError:
        return None


def read_json(path):
    text = read_text(path)
    if text is None:
        return None
    try:
        return json.loads(text)
    except ValueError as e:
        return {"unreadable": f"{path}: {e}"}


def psnr(v):
    if v is None:
        return "-"
    return "inf" if v >= 999.0 else f"{v:.1f}"


def num(v, spec=".4g"):
    return "-" if v is None else format(v, spec)


def main(folder):
    steps = []
    for line in (read_text(os.path.join(folder, "steps.tsv")) or "").splitlines():
        name, status, seconds, limit = (line.split("\t") + ["", "", "", ""])[:4]
        steps.append({"step": name, "status": int(status), "seconds": int(seconds),
                      "limit_s": int(limit),
                      "result": "ok" if status == "0" else "timed out" if status == "124"
                      else f"failed ({status})"})
    selftests = {}
    for kind in ("gpu", "cpu"):
        s = read_json(os.path.join(folder, f"selftest-{kind}", "selftest.json"))
        if s is not None:
            selftests[kind] = s
    bench = {part: read_json(os.path.join(folder, "bench", f"{part}.json"))
             for part in ("table1", "latency", "ceiling")}
    bench_meta = read_json(os.path.join(folder, "bench", "bench.json")) or {}
    main_kind = "gpu" if "gpu" in selftests else "cpu"
    main_test = selftests.get(main_kind)

    # Agreement per mode: the device checked, PoCL, both against the reference run here.
    agreement = []
    by_mode = (main_test or {}).get("by_mode", {})
    cpu_modes = selftests.get("cpu", {}).get("by_mode", {}) if main_kind == "gpu" else {}
    for mode in MODES:
        m = by_mode.get(mode)
        if not m:
            continue
        c = cpu_modes.get(mode, {})
        agreement.append({
            "mode": mode, "cases": m.get("cases"), "failed": m.get("failed"),
            "device_vs_reference_min_psnr": m.get("opencl_vs_reference_min_psnr"),
            "device_vs_reference_max_abs": m.get("opencl_vs_reference_max_abs"),
            "pocl_vs_reference_min_psnr": m.get("peer_vs_reference_min_psnr",
                                                c.get("opencl_vs_reference_min_psnr")),
            "pocl_vs_reference_max_abs": m.get("peer_vs_reference_max_abs",
                                               c.get("opencl_vs_reference_max_abs")),
            "device_vs_pocl_min_psnr": m.get("opencl_vs_peer_min_psnr"),
            "device_vs_pocl_max_abs": m.get("opencl_vs_peer_max_abs"),
        })

    table1 = []
    for v in bench["table1"] or []:
        if not isinstance(v, dict):
            continue
        modes = v.get("modes", {})
        for mode, r in sorted(modes.items(), key=lambda kv: MODES.index(kv[0]) if kv[0] in MODES else 99):
            table1.append({"volume": v.get("label"), "key": v.get("volume"), "dims": v.get("dims"),
                           "image": v.get("image"), "mode": mode, "fps_wall": r.get("fps_wall"),
                           "fps_raycast_only": r.get("fps_raycast_only"),
                           "raycast_ms": r.get("raycast_ms"), "paper_fps_k4200": r.get("paper_fps"),
                           "light_build_ms": v.get("light_build_ms"),
                           "shape_prepass_ms": v.get("shape_prepass_ms")})
    latency = [r for r in bench["latency"] or [] if isinstance(r, dict)]
    # ceiling.json: {"ceiling": [per volume], "sweeps": [light sweep by direction and scale]}
    ceiling_part = bench["ceiling"] or {}
    if isinstance(ceiling_part, list):  # the layout before the sweep breakdown
        ceiling_part = {"ceiling": ceiling_part, "sweeps": []}
    ceiling = [r for r in ceiling_part.get("ceiling", []) if isinstance(r, dict)]
    sweeps = [row for v in ceiling_part.get("sweeps", []) if isinstance(v, dict)
              for row in v.get("rows", []) if isinstance(row, dict)]

    ok = (bool(steps) and all(s["status"] == 0 for s in steps) and main_test is not None
          and all(t.get("ok") for t in selftests.values()))
    report = {
        "keylight_device_check": 1, "ok": ok, "machine": read_text(os.path.join(folder, "machine.txt")),
        "devices": read_text(os.path.join(folder, "devices.txt")), "steps": steps,
        "checked_device": (main_test or {}).get("device"),
        "pocl_device": selftests["cpu"].get("device") if main_kind == "gpu" and "cpu" in selftests else None,
        "agreement_by_mode": agreement,
        "selftest": {k: {key: t.get(key) for key in ("ok", "cases_run", "failed", "skipped", "quick",
                                                     "elapsed_s")} for k, t in selftests.items()},
        "selftest_failures": [{"device": k, "case": c["name"], "failures": c["failures"]}
                              for k, t in selftests.items() for c in t.get("cases", [])
                              if not c.get("passed")],
        "bench_level": bench_meta.get("level"), "bench_machine": bench_meta.get("machine"),
        "table1": table1, "latency": latency, "ceiling": ceiling, "light_sweeps": sweeps,
    }
    with open(os.path.join(folder, "report.json"), "w") as f:
        json.dump(report, f, indent=2)
        f.write("\n")

    dev = report["checked_device"] or {}
    md = [f"# keylight device check: {'passed' if ok else 'FAILED'}", ""]
    if dev:
        md.append(f"Device checked: **{dev.get('name', '?')}** [{dev.get('platform', '?')}], "
                  f"{dev.get('type', '?')}, driver {dev.get('driver_version', '?')}, "
                  f"{dev.get('sampling', '?')} sampling.")
    else:
        md.append("No device was checked: see the steps and devices.txt below.")
    if report["pocl_device"]:
        md.append(f"Also: {report['pocl_device'].get('name')} [{report['pocl_device'].get('platform')}].")
    elif main_kind == "gpu":
        md.append("PoCL is not installed here: agreement is GPU against the reference only.")
    md += ["", "```", (report["machine"] or "").strip(), "```", "",
           "## Steps", "", "| step | result | seconds | limit s |", "|---|---|---|---|"]
    md += [f"| {s['step']} | {s['result']} | {s['seconds']} | {s['limit_s']} |" for s in steps]
    md += ["", "## OpenCL devices", "", "```", (report["devices"] or "").strip(), "```", ""]

    label = "GPU" if main_kind == "gpu" else "device"
    md += ["## Agreement per mode (worst case; PSNR dB of the float images, max abs)", "",
           "Against the reference renderer run on this machine (double precision, all cores); "
           "bounds: goldens' sidecars and the image tests' 60 dB / 5e-4.", "",
           f"| mode | cases | failed | {label} vs reference | PoCL vs reference | {label} vs PoCL |",
           "|---|---|---|---|---|---|"]
    for a in agreement:
        md.append(f"| {a['mode']} | {a['cases']} | {a['failed']} | "
                  f"{psnr(a['device_vs_reference_min_psnr'])} ({num(a['device_vs_reference_max_abs'], '.2e')}) | "
                  f"{psnr(a['pocl_vs_reference_min_psnr'])} ({num(a['pocl_vs_reference_max_abs'], '.2e')}) | "
                  f"{psnr(a['device_vs_pocl_min_psnr'])} ({num(a['device_vs_pocl_max_abs'], '.2e')}) |")
    for k, t in selftests.items():
        md.append("")
        md.append(f"selftest-{k}: {t.get('cases_run')} cases, {t.get('failed')} failed"
                  f"{' (quick)' if t.get('quick') else ''}, {num(t.get('elapsed_s'), '.0f')} s; "
                  f"per case: selftest-{k}/selftest.md, difference images selftest-{k}/*.diff.png.")
        for s in t.get("skipped", []):
            md.append(f"Skipped {s['dataset']}: {s['reason']}.")
    for f_ in report["selftest_failures"]:
        md.append(f"\n**FAIL** {f_['device']} {f_['case']}: {f_['failures']}")

    md += ["", f"## Table 1: fps ({bench_meta.get('level', '?')} level), beside the paper's Quadro K4200",
           "", "fps = 1000 / median wall ms of one `Renderer::render` (camera orbiting, light "
           "fixed, read-back included); ray-cast-only fps from the profiling events.", "",
           "| volume | data size | image | mode | fps | ray-cast-only fps | paper K4200 fps | fps / paper |",
           "|---|---|---|---|---|---|---|---|"]
    for r in table1:
        ratio = (r["fps_wall"] / r["paper_fps_k4200"]) if r["fps_wall"] and r["paper_fps_k4200"] else None
        md.append(f"| {r['volume']} | {r['dims']} | {r['image']} | {r['mode']} | {num(r['fps_wall'])} | "
                  f"{num(r['fps_raycast_only'])} | {num(r['paper_fps_k4200'])} | {num(ratio, '.2f')} |")
    md += ["", "## Light-change latency (key light moved, GI+L+O frame finished on the host)", "",
           "| volume | light scale | light grid | latency ms | light sweep ms | ray cast ms |",
           "|---|---|---|---|---|---|"]
    for r in latency:
        md.append(f"| {r.get('volume')} | {r.get('light_scale')} | {r.get('light_dims')} | "
                  f"{num(r.get('latency_ms'))} | {num(r.get('light_sweep_ms'))} | {num(r.get('raycast_ms'))} |")
    md += ["", "## Machine ceiling (million samples per second; share of the bare march)", "",
           "| volume | ceiling | ray GI | ray GI+L+O | light sweep Mcells/s | shape Mvoxels/s |",
           "|---|---|---|---|---|---|"]
    for r in ceiling:
        md.append(f"| {r.get('volume')} | {num(r.get('ceiling_msamples_per_s'), '.4g')} | "
                  f"{num(r.get('raycast_gi_msamples_per_s'), '.4g')} ({num(r.get('fraction_raycast_gi'), '.0%')}) | "
                  f"{num(r.get('raycast_gi_l_o_msamples_per_s'), '.4g')} ({num(r.get('fraction_raycast_gi_l_o'), '.0%')}) | "
                  f"{num(r.get('light_mcells_per_s'), '.4g')} | {num(r.get('shape_mvoxels_per_s'), '.4g')} |")
    md += ["", "## Light sweep by direction (swept cells per second against the ceiling)", "",
           "| volume | scale | light | axes | ms | ms per sweep | Mcells/s | of ceiling | sweep / GI+L+O ray cast |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in report["light_sweeps"]:
        md.append(f"| {r.get('volume')} | {r.get('scale')} | {r.get('direction')} | {r.get('sweep_axes')} | "
                  f"{num(r.get('light_ms'))} | {num(r.get('ms_per_sweep'))} | "
                  f"{num(r.get('swept_mcells_per_s'), '.4g')} | {num(r.get('fraction_of_ceiling'), '.0%')} | "
                  f"{num(r.get('sweep_over_table1_raycast'), '.2f')} |")
    md.append("")
    with open(os.path.join(folder, "report.md"), "w") as f:
        f.write("\n".join(md))
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2 or not os.path.isdir(sys.argv[1]):
        sys.exit("report.py: expected the device-check folder as the one argument")
    sys.exit(main(sys.argv[1]))

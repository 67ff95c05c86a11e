#!/usr/bin/python3
"""Plots and trend table of a `drumsim sweep` directory.

Usage: /usr/bin/python3 tools/plot_study.py SWEEP_DIR

Reads SWEEP_DIR/study.json (the grid) and SWEEP_DIR/results.csv (one row per run), plus each
run's alpha_trace.csv and cov.csv, and writes
  SWEEP_DIR/plots/alpha_trace.png        alpha(t) of one tablet (the paper's Fig. 3)
  SWEEP_DIR/plots/<metric>_<series>.png  T_s, sigma (Fig. 4), T_c (Fig. 5; also debounced when
                                         analysis.debounce > 0), repose angle against
                                         the series' x axis, one curve per value of its second
                                         axis, backends side by side, error bars = std over seeds;
                                         y axis from 0, the legend gives each curve's change
                                         from its first to its last point
  SWEEP_DIR/plots/cov_<series>.png       CoV(t) of every case, log-log, with a t^-1/2 guide
  SWEEP_DIR/trends.md                    each trend claim of the paper the study has data for,
                                         against the measurement (the others named in one line)
Figures are at least 1050 px wide (DPI x MIN_WIDTH_IN). Call it with /usr/bin/python3 (Debian's
matplotlib); it uses the Agg backend (no display).
Exit code 3: matplotlib cannot be imported (trends.md is still written).
"""
import csv
import io
import json
import math
import os
import sys

EXIT_NO_MATPLOTLIB = 3
EXIT_BAD_INPUT = 4  # study.json or results.csv not as drumsim sweep writes them

# (summary field, symbol, axis label, file stem)
METRICS = [
    ("surface_time_mean_s", "T_s", "mean surface time $T_s$ [s]", "ts"),
    ("surface_time_std_s", "σ", "deviation of surface time $\\sigma$ [s]", "sigma"),
    ("circulation_time_mean_s", "T_c", "mean circulation time $T_c$ [s]", "tc"),
    ("circulation_time_mean_debounced_s", "T_c (debounced)",
     "mean circulation time, debounced [s]", "tc_debounced"),
    ("repose_angle_deg", "θ", "dynamic angle of repose [deg]", "repose"),
]

# How a factor key is shown: (axis label, scale, legend format).
FACTORS = {
    "drum.rpm": ("rotation speed [rpm]", 1.0, "{:g} rpm"),
    "tablets.count": ("number of tablets N", 1.0, "N = {:g}"),
    "tablets.fill": ("fill [%]", 100.0, "fill {:g} %"),
    "tablets.diameter": ("tablet diameter [mm]", 1000.0, "d = {:g} mm"),
}

# The paper's trend claims (reference/contact-model.md): metric, factor kind, expected sign.
KINDS = {"drum.rpm": "speed", "tablets.count": "loading", "tablets.fill": "loading",
         "tablets.diameter": "size"}
CLAIMS = [
    ("T_s falls as rotation speed rises", "surface_time_mean_s", "speed", -1),
    ("T_s falls as loading rises", "surface_time_mean_s", "loading", -1),
    ("T_s grows with tablet size", "surface_time_mean_s", "size", +1),
    ("σ falls as rotation speed rises", "surface_time_std_s", "speed", -1),
    ("σ falls as loading rises", "surface_time_std_s", "loading", -1),
    ("σ grows with tablet size", "surface_time_std_s", "size", +1),
    # The paper shows T_c in Fig. 5 and says only that it agrees "qualitatively with experimental
    # results"; the direction with speed is the reference notes' reading (contact-model.md).
    ("T_c falls as rotation speed rises (reference notes; the paper gives no direction)",
     "circulation_time_mean_s", "speed", -1),
    ("(diagnostic) debounced T_c falls as rotation speed rises",
     "circulation_time_mean_debounced_s", "speed", -1),
    # No direction is claimed for these; shown because the two T_c definitions disagree.
    ("(diagnostic) T_c rises with loading", "circulation_time_mean_s", "loading", +1),
    ("(diagnostic) debounced T_c rises with loading", "circulation_time_mean_debounced_s",
     "loading", +1),
    ("(diagnostic) T_c grows with tablet size", "circulation_time_mean_s", "size", +1),
    ("(diagnostic) debounced T_c grows with tablet size", "circulation_time_mean_debounced_s",
     "size", +1),
]


# How a factor kind is named in trends.md's line of claims left out.
KIND_WORDS = {"speed": "rotation speed", "loading": "loading", "size": "tablet size"}
DEBOUNCED = "circulation_time_mean_debounced_s"


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return math.nan
    return v if math.isfinite(v) else math.nan


def mean_std(values):
    v = [x for x in values if not math.isnan(x)]
    if not v:
        return math.nan, math.nan
    m = sum(v) / len(v)
    s = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
    return m, s


def debounce_on(rows):
    """Whether any of these runs debounced (analysis.debounce > 0): with 0 the debounced T_c is
    the literal one, and its plot and trend rows would repeat those of T_c. Results without a
    debounce_s column: whether any debounced T_c differs from the literal one."""
    if rows and "debounce_s" in rows[0]:
        return any(number(r["debounce_s"]) > 0 for r in rows)
    return any(number(r.get(DEBOUNCED)) != number(r.get("circulation_time_mean_s"))
               and not math.isnan(number(r.get(DEBOUNCED))) for r in rows)


def factor_text(key, value):
    label, scale, fmt = FACTORS.get(key, (key, 1.0, key.split(".")[-1] + " = {:g}"))
    v = number(value)
    return fmt.format(v * scale) if not math.isnan(v) else f"{key} = {value}"


def load(sweep):
    with open(os.path.join(sweep, "study.json")) as f:
        study = json.load(f)
    path = os.path.join(sweep, "results.csv")
    rows = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        for r in reader:
            # csv puts surplus fields under None and fills missing ones with None (a row cut
            # off, or with extra commas): plotted as if whole, before.
            if None in r or None in r.values():
                n = sum(v is not None for k, v in r.items() if k is not None) + len(r.get(None, []))
                raise ValueError(f"{path}: line {reader.line_num}: {n} fields where the header "
                                 f"has {len(reader.fieldnames)}")
            if r["status"] == "done":
                rows.append(r)
    return study, rows


def backends_of(study, rows):
    seen = [b for b in study["backends"] if any(r["backend"] == b for r in rows)]
    return seen or sorted({r["backend"] for r in rows})


def table(series, rows, backend, metric):
    """{curve value: [(x, mean, std, n)]} of one series, one backend; curve None for 1-D."""
    axes = series["vary"]
    xkey = axes[0]["key"]
    ckey = axes[1]["key"] if len(axes) > 1 else None
    curves = axes[1]["values"] if ckey else [None]
    out = {}
    for cv in curves:
        pts = []
        for xv in axes[0]["values"]:
            ys = [number(r.get(metric)) for r in rows
                  if r["backend"] == backend and series["name"] in r["series"].split(";")
                  and number(r[xkey]) == number(xv)
                  and (ckey is None or number(r[ckey]) == number(cv))]
            if ys:
                m, s = mean_std(ys)
                # (the seeds that have a value: a run without one is not a seed of the mean)
                pts.append((number(xv), m, s, sum(1 for y in ys if not math.isnan(y))))
        out[cv] = pts
    return out


def curve_label(series, index):
    axis = series["vary"][1]
    if axis.get("labels"):
        return axis["labels"][index]
    return factor_text(axis["key"], axis["values"][index])


# ---------------------------------------------------------------------------------------------
# Trends

def spearman(xs, ys):
    def ranks(v):
        order = sorted(range(len(v)), key=lambda i: v[i])
        r = [0.0] * len(v)
        for rank, i in enumerate(order):
            r[i] = rank
        return r
    if len(xs) < 3:
        return math.nan
    rx, ry = ranks(xs), ranks(ys)
    n = len(xs)
    return 1 - 6 * sum((a - b) ** 2 for a, b in zip(rx, ry)) / (n * (n * n - 1))


def sequences(study, rows, backend, metric, kind):
    """Every run of the metric along a factor of this kind, the other factor held fixed."""
    out = []
    for s in study["series"]:
        axes = s["vary"]
        for k, axis in enumerate(axes):
            if KINDS.get(axis["key"]) != kind:
                continue
            t = table(s, rows, backend, metric)
            if len(axes) == 1:
                out.append((s["name"], "", [(x, m) for x, m, _, _ in t[None]]))
                continue
            if k == 0:  # along x, one sequence per curve
                for ci, cv in enumerate(axes[1]["values"]):
                    out.append((s["name"], curve_label(s, ci), [(x, m) for x, m, _, _ in t[cv]]))
            else:  # along the curves, one sequence per x value
                for xv in axes[0]["values"]:
                    seq = []
                    for cv in axes[1]["values"]:
                        for x, m, _, _ in t[cv]:
                            if x == number(xv):
                                seq.append((number(cv), m))
                    out.append((s["name"], factor_text(axes[0]["key"], xv), seq))
    # Series can share runs (the 4 mm / 911-tablet curve is in both the loading and the size
    # series): a sequence with the same points as an earlier one is the same runs, counted once
    # (distinct runs with equal values to all digits do not occur; all-zero sequences, which
    # could, are no data in verdict()).
    seen, unique = set(), []
    for n, h, seq in out:
        points = tuple((x, y) for x, y in seq if not math.isnan(y))
        if points in seen:
            continue
        seen.add(points)
        unique.append((n, h, list(points)))
    return unique


# A change of less than this fraction of the first value is "flat": with one run per point it
# cannot be told from the seed-to-seed noise. About 1.6 standard deviations of a first-to-last
# difference (sqrt 2 x one run's) from the default case's spread over seeds 1-6 (T_s 0.9 %,
# sigma 1.5 %, T_c 3.1 %; tests/golden/yamane1995.json); T_c's for the debounced T_c too.
FLAT = {"surface_time_mean_s": 0.02, "surface_time_std_s": 0.035,
        "circulation_time_mean_s": 0.07, "circulation_time_mean_debounced_s": 0.07}


def verdict(seqs, sign, flat_at=0.02):
    # A sequence of zeros (no tablet sprayed in any of its runs) says nothing about a trend.
    usable = [q for q in seqs if len(q[2]) >= 2 and any(y != 0 for _, y in q[2])]
    if not usable:
        return "no data", 0, 0, 0, 0
    def change(q):
        return (q[-1][1] - q[0][1]) * sign
    flat = sum(1 for _, _, q in usable if abs(change(q)) <= flat_at * abs(q[0][1]))
    right = sum(1 for _, _, q in usable if change(q) > flat_at * abs(q[0][1]))
    mono = sum(1 for _, _, q in usable
               if change(q) > flat_at * abs(q[0][1])
               and all((b[1] - a[1]) * sign > 0 for a, b in zip(q, q[1:])))
    n = len(usable)
    word = ("holds" if right == n else "partly" if 2 * right > n
            else "flat" if flat == n else "does not hold")
    return word, right, mono, flat, n


def describe(seq, metric):
    unit = "°" if metric.endswith("_deg") else " s"
    (x0, y0), (x1, y1) = seq[0], seq[-1]
    if not y0:  # (printed "+nan %")
        return f"{y0:.3g}→{y1:.3g}{unit} (from 0)"
    return f"{y0:.3g}→{y1:.3g}{unit} ({100 * (y1 - y0) / y0:+.0f} %)"


def varied_kinds(study):
    return {KINDS.get(axis["key"]) for s in study["series"] for axis in s["vary"]}


def write_trends(sweep, study, rows):
    lines = [f"# Trend claims of the paper against `{study['name']}`"
             + (f" ({study['title']})" if study.get("title", study["name"]) != study["name"] else ""),
             "",
             f"Seeds: {', '.join(map(str, study['seeds']))}. A claim *holds* when every "
             "sequence (the factor varied, the other held fixed) changes in the claimed "
             "direction from its first to its last value by more than a threshold (2 % of "
             "the first value for T_s, 3.5 % for σ, 7 % for T_c: about 1.6 standard deviations "
             "of such a difference over seeds; a smaller change is *flat*, since one run per "
             "point cannot tell it from the seeds' noise); *partly* when more than half do; "
             "*flat* when all are. *monotone* counts those where every step goes that way. "
             "Sequences shared by two series (the same runs) count once. Only the claims this "
             "study has data for are listed; the others are named below each table.", ""]
    kinds = varied_kinds(study)
    for b in backends_of(study, rows):
        table_lines, skipped = [], {}  # skipped: reason -> claims, in order of first appearance
        debounced = debounce_on([r for r in rows if r["backend"] == b])
        for text, metric, kind, sign in CLAIMS:
            if kind not in kinds:
                skipped.setdefault(f"no series varies {KIND_WORDS[kind]}", []).append(text)
                continue
            if metric == DEBOUNCED and not debounced:
                skipped.setdefault("analysis.debounce is 0, so the debounced T_c is the literal "
                                   "one", []).append(text)
                continue
            seqs = sequences(study, rows, b, metric, kind)
            word, right, mono, flat, n = verdict(seqs, sign, FLAT.get(metric, 0.02))
            if word == "no data":
                along = KIND_WORDS[kind]
                zeros = any(len(q) >= 2 for _, _, q in seqs)  # verdict(): all-zero sequences
                reason = (f"{b}'s values along {along} are all 0 (no tablet sprayed)" if zeros
                          else f"fewer than two {b} values along {along}")
                skipped.setdefault(reason, []).append(text)
                continue
            detail = "<br>".join(
                f"{name}{' ' + held if held else ''}: {describe(q, metric)}"
                for name, held, q in seqs if len(q) >= 2)
            count = (f"{right}/{n} in direction, {mono}/{n} monotone"
                     + (f", {flat}/{n} flat" if flat else ""))
            table_lines.append(f"| {text} | **{word}** | {count} | {detail or '–'} |")
        lines += [f"## {b}", ""]
        if table_lines:
            lines += ["| claim | verdict | sequences | first → last value, by sequence |",
                      "|---|---|---|---|"] + table_lines + [""]
        else:
            lines += ["No claim has data here.", ""]
        if skipped:
            n = sum(len(v) for v in skipped.values())
            lines += [f"Not listed ({n} of {len(CLAIMS)}): "
                      + "; ".join(f"{reason}: {', '.join(claims)}"
                                  for reason, claims in skipped.items()) + ".", ""]
    with open(os.path.join(sweep, "trends.md"), "w") as f:
        f.write("\n".join(lines))


# ---------------------------------------------------------------------------------------------
# Plots

def study_title(study):
    """The study's [study] title as a plot-title prefix (none when it is just the name)."""
    title = study.get("title", study["name"])
    return "" if title == study["name"] else f"{title} — "


# Figure size: DPI and a width of at least MIN_WIDTH_IN, so that every figure is at least
# 1050 px wide (a panel grid narrower than that is scaled up, its height by at most 1.3).
DPI = 150
MIN_WIDTH_IN = 7.0


def figsize(ncols, nrows, panel_w, panel_h):
    scale = max(1.0, MIN_WIDTH_IN / (ncols * panel_w))
    return ncols * panel_w * scale, nrows * panel_h * min(scale, 1.3)


def save(plt, fig, path, footer=None):
    """Lays out, saves and closes fig; footer: a note in small type under the panels."""
    if footer:
        fig.text(0.5, 0.01, footer, ha="center", va="bottom", fontsize=7.5, color="0.3")
        h = fig.get_size_inches()[1]
        fig.tight_layout(rect=(0, 0.22 / h, 1, 1))
    else:
        fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    plt.close(fig)
    try:  # A palette of 256 colours: a third of the RGBA file, the same to the eye.
        from PIL import Image
        buf.seek(0)
        Image.open(buf).convert("RGB").quantize(256).save(path, "PNG", optimize=True)
    except (ImportError, OSError, ValueError):
        with open(path, "wb") as f:
            f.write(buf.getvalue())
    return path


def relative_change(pts):
    """The change of a curve from its first to its last point, as legend text."""
    if len(pts) < 2:
        return None
    y0, y1 = pts[0][1], pts[-1][1]
    return "from 0" if not y0 else f"{100 * (y1 - y0) / y0:+.1f} %"


def seeds_note(counts):
    """What the error bars are, from the number of runs behind each plotted point."""
    if not counts:
        return ""
    lo, hi = min(counts), max(counts)
    if hi == 1:
        return "one seed per point: no error bars (the seed-to-seed spread is not shown)"
    if lo == hi:
        return f"mean over {hi} seeds, error bars ±1 standard deviation over seeds"
    return (f"mean over {lo}–{hi} seeds per point, error bars ±1 standard deviation over seeds "
            "(none on points of one seed)")


def metric_plot(plt, sweep, study, rows, series, metric):
    field, symbol, ylabel, stem = metric
    if all(math.isnan(number(r.get(field))) for r in rows):
        return None  # e.g. a study without T_c (runs too short for two passes)
    if field == DEBOUNCED and not debounce_on(rows):
        name = f"{stem}_{series['name']}.png"
        old = os.path.exists(os.path.join(sweep, "plots", name))
        print(f"plot_study.py: {name} not drawn: analysis.debounce is 0, so it would repeat "
              f"tc_{series['name']}.png" + (" (the one in plots/ is from an earlier drawing)"
                                            if old else ""))
        return None
    backends = backends_of(study, rows)
    fig, axs = plt.subplots(1, len(backends), figsize=figsize(len(backends), 1, 4.2, 3.8),
                            sharey=True, squeeze=False)
    xkey = series["vary"][0]["key"]
    xlabel, xscale, _ = FACTORS.get(xkey, (xkey, 1.0, ""))
    xticks = [number(v) * xscale for v in series["vary"][0]["values"]]
    drawn, counts, lowest = False, [], 0.0
    for ax, b in zip(axs[0], backends):
        t = table(series, rows, b, field)
        for ci, (cv, pts) in enumerate(t.items()):
            pts = [p for p in pts if not math.isnan(p[1])]
            if not pts:
                continue
            change = relative_change(pts)
            name = curve_label(series, ci) if cv is not None else None
            if change:
                label = f"{name}: {change}" if name else f"first → last point: {change}"
            else:
                label = name
            # No bar on a point of one run (a zero-length bar would still draw its caps).
            yerr = [p[2] if p[3] > 1 else math.nan for p in pts]
            ax.errorbar([p[0] * xscale for p in pts], [p[1] for p in pts],
                        yerr=None if all(math.isnan(e) for e in yerr) else yerr,
                        marker="o", ms=4, capsize=3, label=label)
            counts += [p[3] for p in pts]
            lowest = min([lowest] + [p[1] for p in pts])
            drawn = True
        ax.set_title(b)
        ax.set_xlabel(xlabel)
        if all(not math.isnan(x) for x in xticks) and len(xticks) <= 12:
            ax.set_xticks(xticks)
            ax.set_xticklabels([f"{x:g}" for x in xticks])
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7.5, title="change, first → last point"
                      if len(series["vary"]) > 1 else None, title_fontsize=7.5)
    axs[0][0].set_ylabel(ylabel)
    # The y axis starts at 0 (every metric is a positive time or angle), so that a change of a
    # few per cent looks like one; the legend gives it in per cent.
    if drawn:
        top = axs[0][0].get_ylim()[1]
        axs[0][0].set_ylim(min(0.0, lowest), top * 1.04)
    fig.suptitle(f"{study_title(study)}{symbol}: {series['title']}", fontsize=10)
    path = os.path.join(sweep, "plots", f"{stem}_{series['name']}.png")
    return save(plt, fig, path, f"{seeds_note(counts)} · y axis from 0".lstrip(" ·"))


def readable_log_axis(axis, lo, hi):
    """Plain-number labels on a log axis (not only 10^k, of which a range of one decade may show
    only one), and labels at 2, 3, 5 (under 1.2 decades) or 2, 5 (under 2.5) of each decade."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
    decades = math.log10(hi / lo) if lo > 0 and hi > lo else 0
    subs = (2, 3, 5) if decades < 1.2 else (2, 5) if decades < 2.5 else ()

    def plain(v, _=None):
        return f"{v:g}"

    def minor(v, _=None):
        if v <= 0:
            return ""
        mantissa = round(v / 10 ** math.floor(math.log10(v) + 1e-9), 6)
        return plain(v) if mantissa in subs else ""

    axis.set_major_locator(LogLocator(base=10))
    axis.set_major_formatter(FuncFormatter(plain))
    axis.set_minor_locator(LogLocator(base=10, subs=tuple(range(2, 10))))
    axis.set_minor_formatter(FuncFormatter(minor) if subs else NullFormatter())


def run_dirs(study, case, backend):
    return [os.path.join(r["dir"]) for r in study["runs"]
            if r["case"] == case and r["backend"] == backend]


def read_csv(path):
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def alpha_plot(plt, sweep, study, rows):
    case = study["trace_case"]
    backends = backends_of(study, rows)
    traces = []
    for b in backends:
        for d in run_dirs(study, case, b):
            data = read_csv(os.path.join(sweep, d, "alpha_trace.csv"))
            row = next((r for r in rows if r["dir"] == d), None)
            if data and row:
                traces.append((b, data, number(row.get("spray_threshold")) or 0.5))
                break
    if not traces:
        print(f"plot_study.py: no alpha_trace.csv for case {case}; alpha_trace.png skipped",
              file=sys.stderr)
        return None
    fig, axs = plt.subplots(len(traces), 1, figsize=(8, 2.2 * len(traces)), sharex=True,
                            squeeze=False)
    for ax, (b, data, threshold) in zip(axs[:, 0], traces):
        by_id = {}
        for r in data:
            by_id.setdefault(r["id"], []).append((number(r["t"]), number(r["alpha"])))
        # The traced tablet that spent the longest above the threshold shows the pulses best.
        tid, pts = max(by_id.items(), key=lambda kv: sum(1 for _, a in kv[1] if a > threshold))
        ax.plot([p[0] for p in pts], [0 if math.isnan(p[1]) else p[1] for p in pts], lw=0.7)
        ax.axhline(threshold, color="grey", ls="--", lw=0.8)
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel("α")
        ax.set_title(f"{b}: tablet {tid}, case {case}", fontsize=9)
    axs[-1, 0].set_xlabel("time since rotation start [s]")
    return save(plt, fig, os.path.join(sweep, "plots", "alpha_trace.png"))


def cov_plot(plt, sweep, study, rows, series):
    backends = backends_of(study, rows)
    axes = series["vary"]
    curves = axes[1]["values"] if len(axes) > 1 else [None]
    fig, axs = plt.subplots(len(backends), len(curves),
                            figsize=figsize(len(curves), len(backends), 3.6, 2.9),
                            sharex=True, sharey=True, squeeze=False)
    cmap = plt.get_cmap("viridis")
    drawn, seeds = False, set()
    for bi, b in enumerate(backends):
        for ci, cv in enumerate(curves):
            ax = axs[bi][ci]
            for xi, xv in enumerate(axes[0]["values"]):
                row = next((r for r in rows if r["backend"] == b
                            and series["name"] in r["series"].split(";")
                            and number(r[axes[0]["key"]]) == number(xv)
                            and (cv is None or number(r[axes[1]["key"]]) == number(cv))), None)
                data = read_csv(os.path.join(sweep, row["dir"], "cov.csv")) if row else None
                if not data:
                    continue
                pts = [(number(r["tau"]), number(r["cov"])) for r in data]
                pts = [(t, c) for t, c in pts if t > 0 and c > 0]
                if not pts:
                    continue
                color = cmap(xi / max(1, len(axes[0]["values"]) - 1))
                ax.plot([p[0] for p in pts], [p[1] for p in pts], color=color, lw=1,
                        label=factor_text(axes[0]["key"], xv))
                seeds.add(row["seed"])
                drawn = True
            if not ax.get_lines():
                ax.text(0.5, 0.5, "no runs", transform=ax.transAxes, ha="center",
                        va="center", color="0.5")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.grid(alpha=0.3, which="both")
            title = b if cv is None else f"{b}, {curve_label(series, ci)}"
            ax.set_title(title, fontsize=9)
            if bi == len(backends) - 1:
                ax.set_xlabel("coating time [s]")
            if ci == 0:
                ax.set_ylabel("CoV = σ/T_s")
    if not drawn:
        plt.close(fig)
        print(f"plot_study.py: no cov.csv in series {series['name']}; cov plot skipped",
              file=sys.stderr)
        return None
    # A t^-1/2 guide ending at the panel's median final CoV.
    for ax in axs.flat:
        ends = sorted((ln.get_ydata()[-1], ln.get_xdata()[-1]) for ln in ax.get_lines())
        if not ends:
            continue
        c_end, t_end = ends[len(ends) // 2]
        ts = [t_end / 30, t_end]
        ax.plot(ts, [c_end * math.sqrt(t_end / t) for t in ts], "k--", lw=0.7,
                label="∝ t$^{-1/2}$")
    ax0 = axs[0][0]
    readable_log_axis(ax0.xaxis, *ax0.get_xlim())
    readable_log_axis(ax0.yaxis, *ax0.get_ylim())
    axs[0][-1].legend(fontsize=7)
    fig.suptitle(f"{study_title(study)}CoV(t): {series['title']}", fontsize=10)
    path = os.path.join(sweep, "plots", f"cov_{series['name']}.png")
    all_seeds = ", ".join(map(str, study.get("seeds", [])))
    shown = ", ".join(sorted(seeds, key=number))
    footer = (f"one run per case: seed {shown}"
              + (f" (of seeds {all_seeds})" if all_seeds != shown else "")) if seeds else None
    return save(plt, fig, path, footer)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    sweep = sys.argv[1]
    try:
        study, rows = load(sweep)
        write_trends(sweep, study, rows)
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as e:
        # A damaged sweep directory: one line naming it, not a traceback.
        what = f"no field {e}" if isinstance(e, KeyError) else str(e)
        print(f"plot_study.py: {sweep}: study.json or results.csv is not as drumsim sweep "
              f"writes it: {what}", file=sys.stderr)
        return EXIT_BAD_INPUT
    plots_dir = os.path.join(sweep, "plots")
    if os.path.exists(plots_dir) and not os.path.isdir(plots_dir):
        print(f"plot_study.py: {plots_dir}: exists and is not a directory", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"plot_study.py: cannot import matplotlib ({e}); install python3-matplotlib and "
              "run this script with /usr/bin/python3", file=sys.stderr)
        return EXIT_NO_MATPLOTLIB
    os.makedirs(os.path.join(sweep, "plots"), exist_ok=True)
    written = []
    if rows:
        written.append(alpha_plot(plt, sweep, study, rows))
        for s in study["series"]:
            for m in METRICS:
                written.append(metric_plot(plt, sweep, study, rows, s, m))
            written.append(cov_plot(plt, sweep, study, rows, s))
    for p in written:
        if p:
            print(f"plot_study.py: wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

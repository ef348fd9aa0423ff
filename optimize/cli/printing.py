"""The text ``optimal-gait`` prints (its ``--json`` is the record of gait.json, one object)."""

from __future__ import annotations

from collections.abc import Iterator

from reduced.cli.emit import Result
from reduced.model.units import format_angle


def optimum_lines(record: Result) -> Iterator[str]:
    """The optimum, its limits and its rollout check, as a person reads them."""
    out = record.context["out"]
    yield f"family          {record['family']}   ξ = {record['xi']:.3f}"
    yield (
        f"A* (peak)       {format_angle(record['A_star_rad'])}"
        f"   (NLP {format_angle(record['nlp_A_rad'])}, {record['refine_rounds']} rollout rounds)"
    )
    for name, value in record["parameters"].items():
        if name in ("xi", "A_rad"):  # ξ is on the family line, the two-wave A is A*
            continue
        if isinstance(value, list):
            unit = "rad" if name.endswith("_rad") else ""
            yield (f"  {name:<22} " + " ".join(f"{v:7.3f}" for v in value) + f" {unit}")
        else:
            yield f"  {name:<22} {format_angle(value)}"
    rp = record["righting_phase_rad"]
    fold = record["nlp_fold_phase_rad"]
    yield (
        "fold (NLP)      "
        + ("none" if fold is None else f"ωt = {fold:.3f} rad")
        + "; rollout upright at ωt = "
        + ("never" if rp is None else f"{rp:.3f} rad")
    )
    limit = record["torque_limit_Nm"]
    verdict = "no limit"
    if limit is not None:
        held = "held" if record["torque_within_limit_in_rollout"] else "EXCEEDED"
        binds = "it sets A*" if record["torque_binds"] else "A* is not torque-bound"
        verdict = f"limit {limit:.3f} N·m: {held}; {binds}"
    yield (
        f"peak torque     {record['torque_peak_Nm']:.3f} N·m (quasi-static, every trial's rest "
        f"states) vs {verdict}"
    )
    yield (
        f"peak speed      {record['peak_speed_rad_s']:.3f} rad/s at T = {record['period_s']:g} s"
    )
    if record["fallback_to_two_wave"]:
        fam = record["family"]
        yield f"note            no better {fam} gait found: the two-wave optimum it contains"
    verdict = "rights" if record["rights_in_rollout"] else "does NOT right"
    rolls = " ".join(f"{r:.2f}" for r in record["trial_rolls_per_cycle"])
    yield (
        f"rollout         {verdict}: P_sr = {record['P_sr']:.2f} over "
        f"{len(record['trial_seeds'])} trials (rolls per cycle {rolls})"
    )
    yield f"written         {out / 'gait.json'}, {out / 'schedule.csv'}, plots in {out}"

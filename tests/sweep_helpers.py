"""The sweeps' report (tests/test_sweep.py, tests/test_sweep_mjcf.py): the counts of the files that
generated and of those refused, by reason, written at the end of the run past pytest's capture."""

from __future__ import annotations

import collections

Outcomes = dict[str, tuple[str, str, float]]  # file -> (generated | refused, notes or reason, seconds)


def outcome_lines(outcomes: Outcomes, files: str, oracle: str) -> list[str]:
    """The summary line, the refusals counted by reason, and a line per generated file."""
    generated = [f for f, (kind, _, _) in outcomes.items() if kind == "generated"]
    reasons = collections.Counter(why for kind, why, _ in outcomes.values() if kind == "refused")
    total = sum(seconds for *_, seconds in outcomes.values())
    lines = [f"sweep of {len(outcomes)} {files} files in {total:.0f} s: {len(generated)} generated and matching "
             f"{oracle}, {sum(reasons.values())} refused"]
    lines += [f"  refused, {why}: {count}" for why, count in reasons.most_common()]
    lines += [f"  generated: {f} ({outcomes[f][1]}, {outcomes[f][2]:.0f} s)" for f in generated]
    return lines


def write_report(request, title: str, lines: list[str]) -> None:
    """`lines` under a `title` rule on the terminal, from a module fixture's teardown."""
    reporter = request.config.pluginmanager.get_plugin("terminalreporter")
    capture = request.config.pluginmanager.getplugin("capturemanager")
    if reporter is not None and capture is not None:
        with capture.global_and_fixture_disabled():  # past the capture of the module's teardown
            reporter.write_line("")
            reporter.write_sep("-", title)
            for line in lines:
                reporter.write_line(line)

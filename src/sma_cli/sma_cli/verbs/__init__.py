"""One module per `sma` verb (as ros2cli has one per verb): each names itself, adds its arguments to
a parser and carries the verb out."""

from types import ModuleType

from sma_cli.verbs import (
                           bench,
                           bench_flood,
                           bench_graph,
                           bench_live,
                           bench_recorder,
                           bench_shield,
                           bench_study,
                           bench_thermal,
                           describe,
                           identify,
                           parameters,
                           play,
                           recover,
                           replay_controller,
                           report,
                           rig_key,
                           run,
                           study,
)

VERBS: tuple[ModuleType, ...] = (describe, bench, bench_flood, bench_shield, bench_graph, bench_live, bench_recorder,
                                 bench_thermal, bench_study, parameters, run, report, play, identify, recover,
                                 replay_controller, rig_key, study)

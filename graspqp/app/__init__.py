"""The ``mesh-grasp`` command: parser and main (:mod:`~graspqp.app.cli`), exit codes
(:mod:`~graspqp.app.exits`), option types, object loading, the progress bar, the
subcommands (:mod:`~graspqp.app.commands`), report records and printed tables, the physics
validation of a run's trials (:mod:`~graspqp.app.validation`), the JSON report's schema and
writer (:mod:`~graspqp.app.report`) and the figures (:mod:`~graspqp.app.plots`).

Nothing is imported here, so ``mesh-grasp --help`` pays only for the parser.
"""

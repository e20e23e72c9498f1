"""``python -m teastar_ompl.cli``: the ``teastar`` command."""

from teastar_ompl.cli.entry import run

run()

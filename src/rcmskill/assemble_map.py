"""``python -m rcmskill.assemble_map``: see :mod:`rcmskill.reporting.assemble_map`."""

if __name__ == "__main__":
    from ._cli import command

    command("rcmskill.assemble_map", "rcmskill.reporting.assemble_map")

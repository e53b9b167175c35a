"""``python -m rcmskill.compare``: see :mod:`rcmskill.reporting.compare`."""

if __name__ == "__main__":
    from ._cli import command

    command("rcmskill.compare", "rcmskill.reporting.compare")

"""``python -m rcmskill.bench``: see :mod:`rcmskill.reporting.bench`."""

if __name__ == "__main__":
    from ._cli import command

    command("rcmskill.bench", "rcmskill.reporting.bench")

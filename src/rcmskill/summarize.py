"""``python -m rcmskill.summarize``: see :mod:`rcmskill.reporting.summarize`."""

if __name__ == "__main__":
    from ._cli import command

    command("rcmskill.summarize", "rcmskill.reporting.summarize")

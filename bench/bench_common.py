"""Shared by the bench scripts: how they call slowmark."""


def replacing(cmd):
    """The command with --force when it is a slowmark verb that writes --out.

    The benches write into their own scratch folders and rerun stages there, while slowmark refuses
    an existing output without --force (issue 24). `landmarks define` is left alone: its --force
    also keeps regions that its check finds unusable, and the scripts remove its file first.
    """
    cmd = [str(c) for c in cmd]
    is_slowmark = bool(cmd) and cmd[0].rstrip("/").endswith("slowmark")
    if not is_slowmark or "--out" not in cmd or "--force" in cmd or "--append" in cmd or "define" in cmd:
        return cmd
    return cmd + ["--force"]

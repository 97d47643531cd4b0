"""What several test modules share: scenes built from dicts, a private Xvfb, the window driven by xdotool, the
`lab` script run with fake system tools. Imported as `support` (tests/ is on sys.path under pytest)."""

"""The shipped study specs (TOML), read by name: ``load_spec("paper")``."""

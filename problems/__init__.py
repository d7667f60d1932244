"""Model problems built on pathfollow's public API.

``bratu`` is the classical continuation benchmark (Bratu-Gelfand); the paper's rotor,
shaft and string models join it here.
"""

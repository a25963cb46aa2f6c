//! Python bindings (filled in by the Python-module issue).

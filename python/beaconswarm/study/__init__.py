"""Studies: many trials over conditions, stored in SQLite, then reported and optimised."""

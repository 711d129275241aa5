"""Claims, tables, figures, the reference."""

"""The config: schema, loading, validation once, the named scenarios.

`from mm_drake.config import load_config` stays the public way in (the schema is in
mm_drake.config.schema).
"""

from .schema import load_config

__all__ = ["load_config"]

"""The bag formats a run can be recorded in: names only, so configuration and bag I/O share them.

``recorder.storage`` / ``--storage`` take one of :data:`STORAGE_NAMES` (rosbag2's storage
plugins), ``recorder.compression`` / ``--compression`` one of :data:`COMPRESSIONS` (mcap chunk
compressions). core/bagio/bag.py maps the names to rosbags' writer plugins.
"""

STORAGE_NAMES = ("mcap", "sqlite3")
"""rosbag2 storage plugins (``recorder.storage``, ``--storage``)."""
COMPRESSIONS = ("none", "zstd", "lz4")
"""mcap chunk compressions (``recorder.compression``, ``--compression``)."""

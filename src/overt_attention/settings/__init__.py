"""The configuration: the file's keys (``keys``), parsed once at load into typed, frozen records (``config``)."""

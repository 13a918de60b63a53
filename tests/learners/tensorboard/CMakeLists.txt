# mimic.learners.tensorboard: CRC32C against RFC 3720's vectors, event files read back frame by
# frame and corrupt records named.
mimic_test(NAME test_learners_tensorboard
  SOURCES test_crc32c.cpp test_events.cpp
  DEPS mimic.learners.tensorboard mimic.core)

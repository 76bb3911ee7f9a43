# Checkpoints. The digest is torch-free, so that the checkpoint fuzzer links it alone.
pse_library(pse_checkpoint_digest SRCS checkpoint_digest.cc DEPS pse_proto pse_core)
# Checkpoint files: write, list, read the newest readable, prune.
pse_library(pse_checkpoint_files SRCS checkpoint_files.cc DEPS pse_checkpoint_digest)

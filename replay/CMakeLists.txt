# The replay service's parts (the service itself comes with the distributed-service issue).
pse_library(pse_replay SRCS chunk_check.cc onpolicy_buffer.cc DEPS pse_sim Threads::Threads)

# PSE for every learner: g acting on batches and the draw of g (torch-free),
# and the consistency terms and the copies of a batch under the drawn g
# (LibTorch).
pse_library(pse_exploitation SRCS augment.cc element_draw.cc DEPS pse_sim)
pse_library(pse_consistency SRCS consistency.cc copies.cc DEPS pse_exploitation pse_tensors pse_eigen_ops ${TORCH_LIBRARIES})
target_compile_options(pse_consistency PRIVATE -Wno-unused-parameter)

# Models: the Eigen inference path (no LibTorch) and the LibTorch networks.
pse_library(pse_eigen_policy SRCS policy.cc eigen_policy.cc DEPS pse_proto Eigen3::Eigen)

# Only this target and the learner get LibTorch's flags and headers.
# LibTorch ops computed in Eigen where LibTorch 1.13's CPU kernels are slow on the learners' shapes.
pse_library(pse_eigen_ops SRCS eigen_tanh.cc eigen_log_softmax.cc DEPS Eigen3::Eigen ${TORCH_LIBRARIES})
target_compile_options(pse_eigen_ops PRIVATE -Wno-unused-parameter)

pse_library(pse_networks SRCS networks.cc qmix_mixer.cc graph_networks.cc torch_policy.cc DEPS pse_proto pse_eigen_policy pse_eigen_ops ${TORCH_LIBRARIES})
target_compile_options(pse_networks PRIVATE -Wno-unused-parameter)

# TorchScript export for robots that run LibTorch without pse (pse pull-weights --export).
pse_library(pse_torchscript_export SRCS torchscript_export.cc DEPS pse_eigen_policy ${TORCH_LIBRARIES})
target_compile_options(pse_torchscript_export PRIVATE -Wno-unused-parameter)

# ONNX export for robot stacks (pse export --onnx): Debian's ONNX schema and checker, no LibTorch.
pse_library(pse_onnx_export SRCS onnx_export.cc DEPS pse_eigen_policy onnx)

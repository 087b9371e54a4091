"""The engines that evaluate noise on an OpenCL device: device choice, program building, kernels."""

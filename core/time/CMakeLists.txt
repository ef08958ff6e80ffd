# fusion::time — sample times, interpolation, the watermark-ordered merge. Header-only, pure.
fusion_library(NAME time PUBLIC_DEPS Eigen3::Eigen)

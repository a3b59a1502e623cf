// Eigen for the adjustment core. GCC 12 reports false -Wmaybe-uninitialized positives inside
// Eigen's fixed-size LDLT/triangular kernels (Eigen's own issue tracker, #2563 and related);
// they are silenced for Eigen's headers only, never for our code.
#pragma once

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#pragma GCC diagnostic pop

// Eigen for the adjustment core. GCC 12 reports false -Wmaybe-uninitialized positives inside
// Eigen's fixed-size LDLT/triangular kernels (Eigen's own issue tracker, #2563 and related);
// they are silenced for Eigen's headers only, never for our code.
//
// Eigen's internal range assertions are compiled out (EIGEN_NO_DEBUG) even in -g builds: they
// cost several times the arithmetic of the fixed-size per-observation blocks. Every
// translation unit of the host core that uses Eigen includes it through this header first.
#pragma once

#ifndef EIGEN_NO_DEBUG
#define EIGEN_NO_DEBUG 1
#endif

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#pragma GCC diagnostic pop

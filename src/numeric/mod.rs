//! Numerical building blocks shared by the domains: a bounded, balanced eigenvalue solver
//! (nalgebra's own `complex_eigenvalues` iterates without limit and can hang on badly scaled
//! matrices, such as aeroelastic state matrices with slow lag states).

pub mod eigen;
pub mod fastexp;
pub mod fftlen;
pub mod fftplan;

pub use eigen::eigenvalues;
pub use fftlen::smooth_len;

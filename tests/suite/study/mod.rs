//! Studies: the same CSV for any thread count and any sharding, the summary statistics
//! against independent computations, the streamed metrics against the recorded run's, and
//! the refusals before any run; the achieved damping in every run's row.

mod damping;
mod metrics;
mod runs;
mod statistics;

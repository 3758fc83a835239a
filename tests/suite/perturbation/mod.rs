mod decomposition;
mod manifold_rate;
mod two_time_scale;

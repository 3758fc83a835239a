mod allocations;
mod observe;
mod support;
mod testbed;

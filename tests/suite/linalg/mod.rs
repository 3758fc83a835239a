mod care;
mod solvers;

mod fuzz;
mod inference;
mod inputs;

mod allocations;
mod observe;
mod run;
mod seakeeping;
mod support;
mod synthesis;
mod testbed;

//! Mission decisions (paper Section II-C): the pieces of the blue–red stochastic game that do not
//! depend on its geometry. The game itself, the DP lookup table and the rollout policy arrive with
//! the decision issue; what is here is used by them and tested on its own.

pub mod bayes;

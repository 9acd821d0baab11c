mod gait;
mod qmaze;
mod sim;

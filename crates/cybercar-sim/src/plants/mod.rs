//! The simulated vehicles: the cybercar's kinematic bicycle with actuators, and Soysal's AGV.
pub mod agv;
pub mod bicycle;

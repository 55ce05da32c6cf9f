# Linear and angular velocity.
Vector3 linear
Vector3 angular

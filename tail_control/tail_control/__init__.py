"""State estimation and inner/outer-loop tail control laws, with thin rclpy nodes."""

"""Real-time guidance (no ROS): measured state in, command and plan out."""

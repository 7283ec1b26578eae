"""ebn_core: learning Extended Behavior Networks from demonstration (pure Python, no rclpy)."""

__version__ = "0.1.0"

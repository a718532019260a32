# Defaults of the live_view node (Foxglove WebSocket server).
/**:
  ros__parameters:
    host: 127.0.0.1           # bind address
    port: 8765                # WebSocket port (0: any free port)
    topics: [imu, roll_reference, reference_model_roll, elevons, elevon_difference, sliding_surface, /diagnostics]

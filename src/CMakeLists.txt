# Dependencies point one way: core <- io, euler, lagrange <- coupling <- app (STYLE.md).
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(euler)
add_subdirectory(lagrange)
add_subdirectory(coupling)
add_subdirectory(app)

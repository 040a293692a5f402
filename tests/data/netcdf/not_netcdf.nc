time,depth_m,u_m_s,v_m_s
2023-08-01T00:00:00Z,10,0.21,1.58
2023-08-01T00:00:00Z,20,0.20,1.52
# a CSV file with a .nc name: not NetCDF

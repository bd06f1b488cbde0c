"""ps_guidance: real-time Legendre pseudospectral guidance."""
